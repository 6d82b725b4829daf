"""Reader of the TaskGrasp on-disk format (the authors' release, and ours, which copies it).

Layout under ``<root>/taskgrasp/`` (``root`` may also be the ``taskgrasp/`` folder itself)::

    scans/<object>/fused_pc_clean.npy        (N, 6) float: xyz in metres + rgb 0..255
    scans/<object>/fused_grasps_clean.npy    (M, 4, 4) all stable grasps (optional)
    scans/<object>/grasps/<id>/grasp.npy     (4, 4) annotated grasp, mean-centred object frame
    task1_results.txt                        <object>-<task>-<True|Weak True|False|Weak False>
    task2_results.txt                        <object>-<grasp id>-<task>:<1|0|-1|-2>
    misc.pkl                                 (wn2name, wn2cn, name2cn, name2wn), read safely
    splits_final/{i,o,t}/{0..3}/{train,val,test}_split.txt   (optional)

Every problem is reported with its file and line; nothing is skipped silently. Clouds are
returned mean-centred (the grasps are stored in that frame).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from kg import vocab as V
from kg.errors import TogError

STAGE1_LABELS = {"True": True, "Weak True": True, "False": False, "Weak False": False}
STAGE2_LABELS = {1, 0, -1, -2}  # suitable, unclear, not suitable, undecided; only 1 is positive
SPLIT_KINDS = {"instance": "i", "class": "o", "task": "t", "grasp": "g"}  # "g": ours (not in the release)


class DataFormatError(TogError):
    pass


class MissingLabelsError(TogError):
    """An object that has no grasp labels for the task asked about."""


@dataclass(frozen=True)
class Sample:
    """One labelled grasp-task pair."""

    obj: str
    grasp_id: int
    task: str
    label: int  # 1 positive, 0 negative

    def line(self, raw: int | None = None) -> str:
        """The Stage-2 line format ``obj-id-task:label``."""
        return f"{self.obj}-{self.grasp_id}-{self.task}:{self.label if raw is None else raw}"


def _load_array(path: Path) -> np.ndarray:
    """A ``.npy`` file holding plain numbers; object arrays (pickles) are refused."""
    try:
        return np.load(path, allow_pickle=False)
    except ValueError as exc:
        raise DataFormatError(f"{path}: not a plain numeric array ({exc})") from None


def find_root(path: str | Path) -> Path:
    """The ``taskgrasp/`` folder from a path to it or to the folder holding it."""
    p = Path(path)
    for cand in (p / "taskgrasp", p):
        if (cand / "task2_results.txt").is_file() or (cand / "scans").is_dir():
            return cand
    raise DataFormatError(f"{p}: not a TaskGrasp folder (no taskgrasp/scans or task2_results.txt)")


def parse_stage1(path: Path, tasks: set[str] | None) -> dict[tuple[str, str], str]:
    out: dict[tuple[str, str], str] = {}
    for n, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        head, sep, label = line.rpartition("-")
        obj, sep2, task = head.rpartition("-")
        if not (sep and sep2 and obj) or label not in STAGE1_LABELS:
            raise DataFormatError(f"{path}:{n}: expected <object>-<task>-<True|Weak True|False|Weak False>, got {raw!r}")
        task = _task(task, tasks, path, n)
        out[(obj, task)] = label
    return out


def parse_stage2_line(raw: str, where: str, tasks: set[str] | None) -> tuple[str, int, str, int]:
    line = raw.strip()
    head, sep, label = line.rpartition(":")
    rest, sep2, task = head.rpartition("-")
    obj, sep3, gid = rest.rpartition("-")
    try:
        gid_i, label_i = int(gid), int(label)
    except ValueError:
        gid_i = label_i = None
    if not (sep and sep2 and sep3 and obj) or gid_i is None or label_i not in STAGE2_LABELS:
        raise DataFormatError(f"{where}: expected <object>-<grasp id>-<task>:<1|0|-1|-2>, got {raw!r}")
    return obj, gid_i, _task(task, tasks, *where.rsplit(":", 1)), label_i


def _task(task: str, tasks: set[str] | None, path, line) -> str:
    name = V.task_name(task)
    if tasks is not None and name not in tasks:
        raise DataFormatError(f"{path}:{line}: unknown task {task!r}")
    return name


@dataclass
class TaskGraspData:
    """A loaded dataset: labels in memory, clouds and grasps read on demand."""

    root: Path
    synsets: dict[str, str]  # object -> class synset
    stage1: dict[tuple[str, str], str]  # (object, task) -> stage-1 label
    stage2: dict[tuple[str, int, str], int]  # (object, grasp id, task) -> stage-2 label
    tasks: tuple[str, ...]
    _clouds: dict = field(default_factory=dict, repr=False)
    _grasps: dict = field(default_factory=dict, repr=False)  # (object, grasp id) -> (4, 4), read once
    _memo: dict = field(default_factory=dict, repr=False)  # see memo()

    def memo(self, key, compute):
        """``compute()``, computed once per ``key`` for this loaded dataset (a study's worker runs
        many models on one dataset: splits, frames and crops depend on the data only). The value is
        shared: callers must not change it."""
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    @property
    def objects(self) -> list[str]:
        return sorted(self.synsets)

    @cached_property
    def grasp_ids(self) -> dict[str, list[int]]:
        out = {}
        for obj in self.objects:
            d = self.root / "scans" / obj / "grasps"
            out[obj] = sorted(int(p.name) for p in d.iterdir() if p.name.isdigit()) if d.is_dir() else []
        return out

    def cloud(self, obj: str) -> np.ndarray:
        """``(N, 6) float32`` mean-centred xyz + rgb 0..255."""
        if obj not in self._clouds:
            path = self.root / "scans" / obj / "fused_pc_clean.npy"
            if not path.is_file():
                raise DataFormatError(f"object {obj}: missing {path}")
            pc = _load_array(path).astype(np.float32)
            if pc.ndim != 2 or pc.shape[1] < 3 or not np.isfinite(pc[:, :3]).all():
                raise DataFormatError(f"{path}: expected a finite (N, 6) array, got {pc.shape}")
            pc[:, :3] -= pc[:, :3].mean(axis=0)
            self._clouds[obj] = pc
        return self._clouds[obj]

    def grasp(self, obj: str, gid: int) -> np.ndarray:
        """``(4, 4) float`` pose of grasp ``gid`` in the mean-centred object frame (a new array)."""
        if (obj, gid) not in self._grasps:
            path = self.root / "scans" / obj / "grasps" / str(gid) / "grasp.npy"
            if not path.is_file():
                raise DataFormatError(f"object {obj}: missing grasp file {path}")
            g = _load_array(path)
            if g.shape != (4, 4) or not np.isfinite(g).all():
                raise DataFormatError(f"{path}: expected a finite (4, 4) pose, got {g.shape}")
            self._grasps[(obj, gid)] = g.astype(np.float64)
        return self._grasps[(obj, gid)].copy()

    def grasps(self, obj: str) -> np.ndarray:
        """``(G, 4, 4)`` annotated grasps of an object, by id."""
        return np.stack([self.grasp(obj, i) for i in self.grasp_ids[obj]])

    def require_object(self, obj: str) -> str:
        """``obj`` if the dataset holds it, else :class:`~kg.errors.UnknownNodeError` naming close objects."""
        if obj not in self.synsets:
            import difflib

            from kg.errors import UnknownNodeError

            raise UnknownNodeError(obj, difflib.get_close_matches(obj, self.objects, n=5, cutoff=0.4), kind="object")
        return obj

    def grasp_labels(self, obj: str, task: str) -> tuple[str, list[int | None]]:
        """``(task name, Stage-2 label per grasp of grasp_ids[obj])``, None where a grasp has none;
        :class:`MissingLabelsError` (with the object's valid tasks) when no grasp is labelled."""
        self.require_object(obj)
        t = V.task_name(task)
        labels = [self.stage2.get((obj, g, t)) for g in self.grasp_ids[obj]]
        if all(lab is None for lab in labels):
            s1 = self.stage1.get((obj, t), "not labelled")
            valid = sorted(tt for (o, tt) in self.positive_pairs() if o == obj)
            raise MissingLabelsError(f"{obj} has no grasp labels for {t} (Stage 1: {s1}); valid tasks: " + ", ".join(valid))
        return t, labels

    def positive_pairs(self) -> set[tuple[str, str]]:
        return {k for k, v in self.stage1.items() if STAGE1_LABELS[v]}

    def samples(self, stage1_negatives: bool = True) -> list[Sample]:
        """Every labelled grasp-task pair: Stage-2 labels (1 positive, anything else negative),
        plus every grasp of a Stage-1-negative pair as a negative when ``stage1_negatives``."""
        out = [Sample(o, g, t, int(lab == 1)) for (o, g, t), lab in sorted(self.stage2.items())]
        if stage1_negatives:
            for (o, t), lab in sorted(self.stage1.items()):
                if not STAGE1_LABELS[lab]:
                    out.extend(Sample(o, g, t, 0) for g in self.grasp_ids.get(o, []))
        return out


def load(path: str | Path, tasks: set[str] | None = None) -> TaskGraspData:
    """Read a TaskGrasp folder; ``tasks`` (default: the knowledge graph's tasks) validates task names."""
    root = find_root(path)
    if tasks is None:
        import kg

        tasks = {n for n, x in kg.open().data().nodes.items() if x.type == "task"}
    from kg.instances import object_synsets

    synsets = object_synsets(root)  # misc.pkl, through the restricted unpickler
    for name in ("task1_results.txt", "task2_results.txt"):
        if not (root / name).is_file():
            raise DataFormatError(f"{root}: missing {name}")
    stage1 = parse_stage1(root / "task1_results.txt", tasks)
    stage2: dict[tuple[str, int, str], int] = {}
    p2 = root / "task2_results.txt"
    for n, raw in enumerate(p2.read_text(encoding="utf-8").splitlines(), 1):
        if raw.strip():
            obj, gid, task, lab = parse_stage2_line(raw, f"{p2}:{n}", tasks)
            stage2[(obj, gid, task)] = lab
    for where, keys in (("task1_results.txt", {o for o, _ in stage1}), ("task2_results.txt", {o for o, _, _ in stage2})):
        unknown = sorted(keys - set(synsets))
        if unknown:
            raise DataFormatError(f"{root / where}: object {unknown[0]} is not in misc.pkl")
    missing = [o for o in sorted(synsets) if not (root / "scans" / o).is_dir()]
    if missing:
        raise DataFormatError(f"object {missing[0]}: no folder {root / 'scans' / missing[0]}")
    return TaskGraspData(root, synsets, stage1, stage2, tuple(sorted(tasks)))
