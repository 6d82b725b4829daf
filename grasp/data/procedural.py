"""The embedded procedural TaskGrasp: generated on the user's machine, in the real on-disk format.

For every object (the paper's instance counts per class: 190 objects, 75 classes):

1. a part-labelled mesh of the class's shape family (:mod:`grasp.objects.catalog`), seeded per object;
2. a cloud fused from simulated depth views with sensor noise, xyz + rgb (:mod:`grasp.objects.views`),
   or, with a ``tabletop`` preset, the robot's single view of the object on a table (the table
   removed; grasps from the table-aware sampler given the table and the camera, kept for coverage);
3. 600 stable grasps from the antipodal sampler, 25 kept by farthest point sampling;
4. Stage-1 labels: the paper's Used-For table gives the positive tasks of the class, as many
   other tasks are sampled as negatives; three simulated annotators, majority vote;
5. Stage-2 labels for the 25 grasps and every positive task, from the part rules of
   :mod:`grasp.data.rules`, three annotators with independent noise, majority vote.

Output (``taskgrasp/`` exactly as the release; ``synthetic/`` is a side folder the loader
ignores: meshes, point part labels, annotator votes, the build record)::

    <out>/taskgrasp/scans/<NNN_name>/{fused_pc_clean.npy, fused_grasps_clean.npy, grasps/<id>/grasp.npy}
    <out>/taskgrasp/{task1_results.txt, task2_results.txt, misc.pkl, splits_final/...}
    <out>/synthetic/<NNN_name>/{mesh.ply, point_parts.npy, parts.json}, stage2_votes.tsv, dataset.json

Each object is built into a temporary folder and renamed when complete, so a build that is
killed resumes where it stopped; the label files are written last, atomically.
"""
from __future__ import annotations

import json
import os
import pickle
import shutil
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from grasp import hold
from grasp.data import annotate, rules
from grasp.data.taskgrasp import TaskGraspData
from grasp.heap import keep_freed_memory
from kg.files import atomic_write, cache_dir

VERSION = 1
N_CANDIDATES = 600  # stable grasps sampled per object (the paper)
N_ANNOTATED = 25  # kept by farthest point sampling and labelled (the paper)
SAMPLER_POINTS = 4096  # the sampler sees a resampled cloud of this size


@dataclass(frozen=True)
class Preset:
    name: str
    classes: tuple[str, ...] | None  # None: all 75 classes with the paper's instance counts
    per_class: int | None  # instances per class (None: the paper's counts)
    candidates: int = N_CANDIDATES
    views: str = "fused"  # "fused": multi-view scans (the paper's); "tabletop": one robot camera over a table


TINY_CLASSES = ("mug.n.04", "knife.n.01", "spatula.n.01", "bottle.n.01", "tongs.n.01", "cereal_bowl.n.01")
PRESETS = {
    "default": Preset("default", None, None),
    # a few objects of different families, for tests and quick looks
    "tiny": Preset("tiny", TINY_CLASSES, 1, candidates=300),
    # the robot's clouds: the object on a table seen by one camera, the table-aware sampler and the
    # covering selection of tog infer (grasp.objects.views.tabletop_view, grasp.candidates)
    "tabletop": Preset("tabletop", None, None, views="tabletop"),
    "tiny-tabletop": Preset("tiny-tabletop", TINY_CLASSES, 1, candidates=300, views="tabletop"),
}


def generator_digest(preset: str = "default", seed: int = 0) -> str:
    """Digest of everything that decides the dataset built with ``preset`` and ``seed``: the
    generating code, the parameters, the ontology and the numerical libraries
    (:mod:`grasp.data.generator_identity`)."""
    from dataclasses import asdict

    from grasp.data.generator_identity import generator_digest as digest

    if preset not in PRESETS:
        from kg.errors import TogError

        raise TogError(f"unknown preset {preset!r}; use one of {', '.join(PRESETS)}")
    return digest({"format": VERSION, "preset": asdict(PRESETS[preset]), "seed": seed})


def default_dir(preset: str = "default", seed: int = 0) -> Path:
    """The cache folder of the embedded dataset: named by the generator digest, so that changed
    generator code builds a new dataset instead of reusing an old one."""
    return cache_dir("data") / f"taskgrasp-procedural-{preset}-seed{seed}-{generator_digest(preset, seed)[:16]}"


@dataclass(frozen=True)
class Planned:
    name: str  # NNN_lemma, as the release names its objects
    synset: str
    seed: int
    positive: tuple[str, ...]  # the class's tasks in the paper's Used-For table
    tasks: tuple[str, ...]  # every task of the ontology


def object_plan(preset: Preset, seed: int) -> list[Planned]:
    """The objects to build, from the shipped ontology (classes, instance counts, Used-For)."""
    import kg

    data = kg.open().data()
    classes = {n: x for n, x in data.nodes.items() if x.type == "class"}
    tasks = tuple(sorted(n for n, x in data.nodes.items() if x.type == "task"))
    chosen = preset.classes or tuple(sorted(classes))
    rng = np.random.default_rng(seed)
    plan, i = [], 0
    for synset in chosen:
        class_tasks = sorted(e.tail for e in data.edges.values()
                             if e.relation == "used_for" and e.head == synset and e.source == "stage1")
        k = preset.per_class or classes[synset].instance_count or 1
        per_instance = instance_tasks(class_tasks, k, rng)
        for j in range(k):
            plan.append(Planned(f"{i:03d}_{synset.split('.')[0]}", synset, seed * 100_003 + i,
                                tuple(per_instance[j]), tasks))
            i += 1
    return plan


INSTANCE_TASK_SHARE = 0.35  # chance that an instance suits one of its class's tasks beyond the one it must


def instance_tasks(class_tasks: list[str], k: int, rng: np.random.Generator) -> list[list[str]]:
    """Split a class's Used-For tasks over its ``k`` instances: each task suits at least one
    instance (the paper's table is the union over instances, Stage 1 "if any object in the class"),
    each other instance with probability :data:`INSTANCE_TASK_SHARE`. The paper: about 7 suitable
    tasks per object."""
    out: list[list[str]] = [[] for _ in range(k)]
    for t in class_tasks:
        must = int(rng.integers(k))
        for j in range(k):
            if j == must or rng.random() < INSTANCE_TASK_SHARE:
                out[j].append(t)
    return out


def held_parts(points: np.ndarray, roles: np.ndarray, pose: np.ndarray, object_length: float, role_names) -> rules.HeldParts:
    """What a grasp holds: role shares of the cloud points inside the closing region."""
    from grasp.geometry import DEFAULT_HAND, to_gripper_frame

    local = to_gripper_frame(pose, points)
    inside = DEFAULT_HAND.closing_region().contains(local)
    present = frozenset(role_names[r] for r in np.unique(roles))
    if not inside.any():  # nothing between the fingers: judge by the nearest points
        d = np.linalg.norm(local, axis=1)
        inside = d <= np.sort(d)[min(20, len(d) - 1)]
    held = roles[inside]
    share = {role_names[r]: float((held == r).mean()) for r in np.unique(held)}
    working = np.flatnonzero(roles == role_names.index("working"))
    if len(working):
        dist = float(np.linalg.norm(points[working] - pose[:3, 3], axis=1).min()) / max(object_length, 1e-6)
    else:
        dist = 1.0
    return rules.HeldParts(share, dist, present)


def build_object(plan: Planned, out: Path, candidates: int, views: str = "fused") -> dict:
    """Build one object into ``out`` (its scan and side folders); returns its label record.
    ``views``: ``"fused"`` (the paper's multi-view scans) or ``"tabletop"`` (one robot camera over
    a table; the table-aware sampler with the table and the camera, the covering selection)."""
    from grasp.objects.catalog import make_instance
    from grasp.sampler import sample_grasps, select
    from grasp.objects.views import fused_cloud, tabletop_view

    name, synset, seed = plan.name, plan.synset, plan.seed
    rng = np.random.default_rng(seed)
    obj = make_instance(synset, seed)
    if views == "tabletop":
        cloud, point_parts, eyes = tabletop_view(obj, seed=seed)
    else:
        cloud, point_parts = fused_cloud(obj, seed=seed)
    centred = cloud.copy()
    mean = centred[:, :3].mean(axis=0)
    centred[:, :3] -= mean
    sub = rng.choice(len(centred), size=min(SAMPLER_POINTS, len(centred)), replace=False)
    poses = np.zeros((0, 4, 4))
    from grasp.errors import NoGraspsError
    from grasp.sampler import SamplerConfig

    # hard shapes (wire, wide baskets): other seeds, then a larger seed budget, before giving up
    configs, where = (None, None, SamplerConfig(max_seed_factor=10.0)), {}
    if views == "tabletop":  # the table (z = lowest point of the object) and the camera, mean-centred
        from grasp.candidates import tabletop_config

        configs = (tabletop_config(), tabletop_config(), tabletop_config(max_seed_factor=10.0))
        z_table = float(np.asarray(obj.mesh.vertices)[:, 2].min())
        where = {"table": np.array([0.0, 0.0, 1.0, mean[2] - z_table]), "viewpoint": eyes - mean}
    for attempt, config in enumerate(configs):
        try:
            found = sample_grasps(centred[sub, :3], n=candidates, seed=seed + attempt, config=config, **where)
        except NoGraspsError:
            continue
        poses = found.poses if len(found.poses) > len(poses) else poses
        if len(poses) >= N_ANNOTATED:
            break
    if len(poses) == 0 and views == "tabletop":  # e.g. a book lying flat: wider than the hand, too flat to pinch
        return _skip(out, name, synset, "the table-aware sampler found no grasp in the robot's view")
    if len(poses) == 0:
        from kg.errors import TogError

        raise TogError(f"{name} ({synset}): the sampler found no grasp")
    k = min(N_ANNOTATED, len(poses))  # fewer only when the sampler finds fewer
    if views == "tabletop":
        from grasp.sampler.coverage import select_covering

        keep = select_covering(poses, centred[sub, :3], k, seed=seed)
    else:
        keep = select(poses, k, seed=seed)
    chosen = poses[keep]

    role_names = list(rules.ROLES)
    roles = np.array([role_names.index(obj.part_roles[p]) for p in point_parts], dtype=np.int64)
    length = float(np.ptp(centred[:, :3], axis=0).max())
    held = [held_parts(centred[:, :3], roles, g, length, role_names) for g in chosen]

    positive = list(plan.positive)
    others = [t for t in plan.tasks if t not in positive]
    negative = sorted(rng.choice(others, size=min(len(positive), len(others)), replace=False).tolist())
    stage1 = {t: annotate.stage1_label(True, rng) for t in positive}
    stage1.update({t: annotate.stage1_label(False, rng) for t in negative})
    stage2, votes = {}, []
    for t in positive:  # Stage 2 labels the grasps of every Stage-1-valid pair
        p = np.array([rules.suitability(rules.intent(t), h) for h in held])
        v = annotate.stage2_votes(p, rng)
        lab = annotate.stage2_label(v)
        for gid in range(len(chosen)):
            stage2[f"{gid}-{t}"] = int(lab[gid])
            votes.append([name, gid, t, *map(int, v[gid])])

    tmp_scan = out / "taskgrasp" / "scans" / f".{name}.tmp"
    tmp_side = out / "synthetic" / f".{name}.tmp"
    for d in (tmp_scan, tmp_side):
        shutil.rmtree(d, ignore_errors=True)
        d.mkdir(parents=True)
    np.save(tmp_scan / "fused_pc_clean.npy", cloud.astype(np.float32))
    np.save(tmp_scan / "fused_grasps_clean.npy", poses.astype(np.float32))
    for gid, pose in enumerate(chosen):
        (tmp_scan / "grasps" / str(gid)).mkdir(parents=True)
        np.save(tmp_scan / "grasps" / str(gid) / "grasp.npy", pose)
    import open3d as o3d

    o3d.io.write_triangle_mesh(str(tmp_side / "mesh.ply"), obj.mesh)
    np.save(tmp_side / "point_parts.npy", point_parts.astype(np.int16))
    np.save(tmp_side / "triangle_parts.npy", np.asarray(obj.triangle_labels, dtype=np.int16))
    record = {"name": name, "synset": synset, "seed": seed, "family": obj.family,
              "part_names": list(obj.part_names), "part_roles": list(obj.part_roles),
              "mean_removed": cloud[:, :3].mean(axis=0).tolist(),
              "held": [{"share": h.share, "working_distance": h.working_distance} for h in held],
              "stage1": stage1, "stage2": stage2, "votes": votes, "candidates": int(len(poses))}
    if views != "fused":
        record["views"] = views
    (tmp_side / "parts.json").write_text(json.dumps(record), encoding="utf-8")
    for tmp, final in ((tmp_scan, out / "taskgrasp" / "scans" / name), (tmp_side, out / "synthetic" / name)):
        shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
    return record


SKIPPED = "skipped.json"  # synthetic/<name>/: an object left out of a tabletop dataset, and why


def _skip(out: Path, name: str, synset: str, reason: str) -> dict:
    """Record that ``name`` is left out (written atomically, so a resumed build does not retry it)."""
    record = {"name": name, "synset": synset, "skipped": reason}
    tmp = out / "synthetic" / f".{name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    (tmp / SKIPPED).write_text(json.dumps(record), encoding="utf-8")
    final = out / "synthetic" / name
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    return record


def _build(args) -> dict:
    plan, out, candidates, views = args
    return build_object(plan, Path(out), candidates, views)


def _done(out: Path, name: str) -> dict | None:
    """The record of an object already built completely (both folders renamed into place)."""
    side = out / "synthetic" / name / "parts.json"
    scan = out / "taskgrasp" / "scans" / name / "grasps"
    skipped = out / "synthetic" / name / SKIPPED
    if skipped.is_file():
        try:
            return json.loads(skipped.read_text(encoding="utf-8"))
        except ValueError:
            return None
    if side.is_file() and scan.is_dir():
        try:
            return json.loads(side.read_text(encoding="utf-8"))
        except ValueError:
            return None
    return None


def make(out: str | Path | None = None, preset: str = "default", seed: int = 0, workers: int | None = None,
         progress: bool = True) -> Path:
    """Build (or finish building) a procedural dataset; returns the folder holding ``taskgrasp/``."""
    from tqdm import tqdm

    from kg.errors import TogError

    if preset not in PRESETS:
        raise TogError(f"unknown preset {preset!r}; use one of {', '.join(PRESETS)}")
    p = PRESETS[preset]
    out = Path(out) if out else default_dir(preset, seed)
    (out / "taskgrasp" / "scans").mkdir(parents=True, exist_ok=True)
    (out / "synthetic").mkdir(parents=True, exist_ok=True)
    digest = generator_digest(preset, seed)
    claim = out / "synthetic" / "generator.json"
    if claim.is_file():
        try:
            previous = json.loads(claim.read_text(encoding="utf-8")).get("digest")
        except ValueError:
            previous = None
        if previous != digest:
            raise TogError(f"{out} holds a dataset built by other generator code or settings "
                           f"(digest {str(previous)[:16]}, now {digest[:16]}); remove it or build into another folder")
    else:
        atomic_write(claim, json.dumps({"digest": digest, "preset": preset, "seed": seed}, indent=2))
    keep_freed_memory()  # the sampler's large temporary arrays reuse freed heap (grasp.heap); workers inherit it
    plan = object_plan(p, seed)
    records = {o.name: r for o in plan if (r := _done(out, o.name)) is not None}
    todo = [(o, str(out), p.candidates, p.views) for o in plan if o.name not in records]
    workers = workers or min(2, os.cpu_count() or 1)
    bar = tqdm(total=len(plan), initial=len(records), desc="building objects", unit="obj", disable=not progress)
    if todo:
        if workers > 1 and len(todo) > 1:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                for rec in pool.map(_build, todo):
                    records[rec["name"]] = rec
                    bar.update()
                    hold.reached("object")
        else:
            for args in todo:
                rec = _build(args)
                records[rec["name"]] = rec
                bar.update()
                hold.reached("object")
    bar.close()
    skipped = {n: r["skipped"] for n, r in records.items() if "skipped" in r}
    records = {n: r for n, r in records.items() if n not in skipped}
    write_labels(out, [records[o.name] for o in plan if o.name in records], p, seed, digest, skipped)
    if skipped and progress:
        print(f"note: {len(skipped)} objects left out of this view preset: "
              + "; ".join(f"{n}: {why}" for n, why in sorted(skipped.items())))
    short = {n: len(r["held"]) for n, r in records.items() if len(r["held"]) < N_ANNOTATED}
    if short and progress:
        print(f"note: {len(short)} objects have fewer than {N_ANNOTATED} annotated grasps (the sampler found fewer): "
              + ", ".join(f"{n} {k}" for n, k in sorted(short.items())))
    from grasp.data import splits, taskgrasp

    data = taskgrasp.load(out)
    for kind in ("instance", "class", "task"):
        splits.write_splits(data, kind, folds=4, seed=seed)
    return out


def write_labels(out: Path, records: list[dict], preset: Preset, seed: int, digest: str,
                 skipped: dict[str, str] | None = None) -> None:
    """task1/task2 results, misc.pkl and the side records, from the per-object records
    (``skipped``: objects left out, name -> why; recorded in ``dataset.json``)."""
    t1 = [f"{r['name']}-{t}-{lab}" for r in records for t, lab in sorted(r["stage1"].items())]
    t2 = []
    for r in records:
        for key, lab in sorted(r["stage2"].items(), key=lambda kv: (int(kv[0].split("-")[0]), kv[0])):
            gid, task = key.split("-", 1)
            t2.append(f"{r['name']}-{gid}-{task}:{lab}")
    root = out / "taskgrasp"
    name2wn = {r["name"]: r["synset"] for r in records}
    wn2name = {}
    for r in records:
        wn2name.setdefault(r["synset"], r["synset"].split(".")[0])
    atomic_write(root / "misc.pkl", pickle.dumps((wn2name, {}, {}, name2wn), protocol=4))
    atomic_write(root / "task1_results.txt", "\n".join(t1) + "\n")
    atomic_write(root / "task2_results.txt", "\n".join(t2) + "\n")
    votes = ["object\tgrasp\ttask\ta1\ta2\ta3"] + ["\t".join(map(str, v)) for r in records for v in r["votes"]]
    atomic_write(out / "synthetic" / "stage2_votes.tsv", "\n".join(votes) + "\n")
    atomic_write(out / "synthetic" / "dataset.json", json.dumps({
        "generator": "tog procedural TaskGrasp", "version": VERSION, "generator_digest": digest,
        "preset": preset.name, "seed": seed, "grasps": sum(len(r["held"]) for r in records),
        "objects": len(records), "classes": len({r["synset"] for r in records}),
        "grasps_per_object": {r["name"]: len(r["held"]) for r in records if len(r["held"]) < N_ANNOTATED},
        **({"skipped": dict(sorted(skipped.items()))} if skipped else {}),
    }, indent=2))


def ensure(data_dir: str | Path | None = None, progress: bool = True) -> TaskGraspData:
    """The dataset at ``data_dir``; with none, the default procedural dataset (built on first use)."""
    from grasp.data import taskgrasp

    if data_dir is not None:
        return taskgrasp.load(data_dir)
    d = default_dir()
    if not (d / "synthetic" / "dataset.json").is_file():
        make(d, progress=progress)
    return taskgrasp.load(d)
