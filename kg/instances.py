"""Object instances of a dataset as knowledge-graph nodes (instance-of their class).

Reads the released TaskGrasp's ``misc.pkl`` (``(wn2name, wn2cn, name2cn, name2wn)``) with the
restricted unpickler; ``name2wn`` maps each object (``025_rolling_pin``) to its synset.
``DATA_DIR`` may be the folder that holds ``taskgrasp/`` or ``taskgrasp/`` itself.
"""
from __future__ import annotations

from pathlib import Path

from kg import safe_pickle
from kg.errors import TogError
from kg.records import Edge, KGData, Node


def find_misc(dataset_dir: str | Path) -> Path:
    root = Path(dataset_dir)
    for cand in (root / "taskgrasp" / "misc.pkl", root / "misc.pkl"):
        if cand.is_file():
            return cand
    raise TogError(f"{root}: no taskgrasp/misc.pkl (the object -> synset map of a TaskGrasp dataset)")


def object_synsets(dataset_dir: str | Path) -> dict[str, str]:
    """``{object name: synset}`` from a dataset's ``misc.pkl``."""
    path = find_misc(dataset_dir)
    misc = safe_pickle.load(path)
    if not (isinstance(misc, (tuple, list)) and len(misc) == 4 and isinstance(misc[3], dict)):
        raise TogError(f"{path}: expected a 4-tuple of dicts (wn2name, wn2cn, name2cn, name2wn)")
    name2wn = misc[3]
    bad = [k for k, v in name2wn.items() if not (isinstance(k, str) and isinstance(v, str))]
    if bad:
        raise TogError(f"{path}: name2wn entry {bad[0]!r} is not a string -> string pair")
    return dict(sorted(name2wn.items()))


def instance_records(dataset_dir: str | Path, data: KGData) -> KGData:
    """Instance nodes and instance-of edges for every object of the dataset."""
    out = KGData()
    for obj, synset in object_synsets(dataset_dir).items():
        if synset not in data.nodes or data.nodes[synset].type not in ("class", "concept"):
            raise TogError(f"object {obj}: class {synset} is not in the knowledge graph (add it with `tog kg add-class`)")
        out.add_node(Node(obj, "instance", obj.split("_", 1)[-1].replace("_", " "), "instances"))
        out.add_edge(Edge(obj, "instance_of", synset, "instances"))
    return out
