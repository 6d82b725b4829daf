"""Dataset instances as graph nodes, read through the restricted unpickler."""
from __future__ import annotations

import os
import pickle

import pytest

import kg
from kg import safe_pickle
from kg.errors import TogError
from tests.helpers import write_misc_pkl


def _counts():
    g = kg.open()
    return {n: node.instance_count for n, node in g.data().nodes.items() if node.type == "class"}


def test_with_190_instances_the_graph_has_the_paper_size(tmp_path):
    root = write_misc_pkl(tmp_path, _counts())
    g = kg.open(instances=root)
    s = g.stats("tasks+wordnet+instances")
    assert (s["nodes"], s["edges"]) == (345, 989)
    assert s["nodes_by_type"]["instance"] == 190
    # the taskgrasp/ folder itself works too
    assert kg.open(instances=root / "taskgrasp").stats("tasks+wordnet+instances")["nodes"] == 345
    assert len(g.show("mug.n.04")["instances"]) == 1


class Evil:
    def __reduce__(self):
        return (os.system, ("echo pwned > /dev/null",))


def test_hostile_pickle_is_refused(tmp_path):
    d = tmp_path / "taskgrasp"
    d.mkdir()
    (d / "misc.pkl").write_bytes(pickle.dumps(({}, {}, {}, {"x": Evil()})))
    with pytest.raises(safe_pickle.UnsafePickleError, match="refused to unpickle posix.system"):
        kg.open(instances=tmp_path)


def test_truncated_pickle_and_unknown_class_are_clear(tmp_path):
    d = tmp_path / "taskgrasp"
    d.mkdir()
    (d / "misc.pkl").write_bytes(pickle.dumps(({}, {}, {}, {"001_x": "y"}))[:-3])
    with pytest.raises(safe_pickle.UnsafePickleError, match="not a readable pickle"):
        kg.open(instances=tmp_path)
    (d / "misc.pkl").write_bytes(pickle.dumps(({}, {}, {}, {"001_thing": "thing.n.01"})))
    with pytest.raises(TogError, match="thing.n.01 is not in the knowledge graph"):
        kg.open(instances=tmp_path)
    with pytest.raises(TogError, match="no taskgrasp/misc.pkl"):
        kg.open(instances=tmp_path / "nowhere")
