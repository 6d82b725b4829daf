"""Task-oriented grasping on a user's own capture: the paper's robot pipeline as one call.

    load cloud -> remove the table (RANSAC) -> split objects (DBSCAN) -> pick one
    -> sample 600 stable grasps -> keep 50 by farthest point sampling
    -> score them for the task with a trained model -> rank

The model comes from a run folder (``tog train -o DIR``). The knowledge graph may differ from
the one the model was trained on (``--kg`` with an added class or task): the graph is rebuilt,
every weight is reused, and the new node enters through its text embedding and its edges —
no retraining. Poses are returned in the input frame.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kg.errors import TogError

N_CANDIDATES = 600  # stable grasps sampled (the paper)
N_SCORED = 50  # candidates kept by farthest point sampling and scored (the paper)
MILLIMETRE_EXTENT = 20.0  # a capture wider than this many "metres" is almost surely in millimetres


class InferError(TogError):
    """A capture, run folder or name that the pipeline cannot use."""


@dataclass
class Inference:
    """What :func:`infer` returns: the scored candidates, best first, and how they were obtained."""

    poses: np.ndarray  # (K, 4, 4) float, ranked best first, input frame
    scores: np.ndarray  # (K,) float32 in [0, 1], descending
    task: str  # the task node name (``pour``)
    object_class: str  # the class node name (``mug.n.04``)
    object_cloud: np.ndarray  # (M, 3+) float, the segmented object, input frame
    timings: dict = field(default_factory=dict)  # seconds per stage: load, model, segmentation, sampling, scoring
    model: dict = field(default_factory=dict)  # run (folder), kind (model name), preset, variant
    graph: dict = field(default_factory=dict)  # variant, nodes, edges, digest, spec
    warnings: list = field(default_factory=list)  # str, one per thing the user should know


def default_run_config():
    """The run that makes the default model: GCNGrasp on tasks+wordnet, the ``fast`` preset, the
    held-out-*grasp* split, fold 0: every object, class and task of the data is trained on (a
    quarter of each object's grasps are held out to stop early and to test), so no task a user
    asks for was left out of its training, as a held-out-task split leaves 14 (e.g. screw)."""
    from grasp.experiments.config import RunConfig

    return RunConfig(split="grasp", fold=0)


def default_run_dir() -> Path:
    """``<cache>/models/gcngrasp-default-<key>``; the key names the default run's configuration and
    its model preset, so a release that changes the model trains a new default instead of loading
    a checkpoint that no longer fits."""
    import hashlib
    import json
    from dataclasses import asdict

    from grasp.model.config import preset
    from kg.files import cache_dir

    cfg = default_run_config()
    key = hashlib.sha256(json.dumps([cfg.to_json(), asdict(preset(cfg.preset))], sort_keys=True,
                                    default=str).encode()).hexdigest()[:12]
    return cache_dir("models", f"gcngrasp-default-{key}")


def ensure_default_model(progress: bool = True) -> Path:
    """The run folder of the default model (:func:`default_run_config`), trained once on the
    embedded dataset on first use. Training is imported only then: loading and scoring a model
    never import it."""
    from grasp.experiments.checkpoint import CHECKPOINT
    from grasp.experiments.train import run

    d = default_run_dir()
    if not (d / CHECKPOINT).is_file() or not (d / "metrics.json").is_file():
        run(default_run_config(), d, progress=progress)
    return d


def load_model(run_dir: str | Path, kg_spec: str | None = None):
    """The trained model of a run folder, ready to score, on the graph ``kg_spec`` names.

    Args:
        run_dir: a folder written by ``tog train`` (``config.json`` and ``checkpoint.pt``).
        kg_spec: the knowledge graph to score on (default: the graph the run was trained with).
            A graph with added classes or tasks reuses every weight (the new nodes enter through
            their frozen text embeddings); models that learned one row per node refuse it.
    Returns:
        ``(model, run config, adjacency, graph)``: the :class:`~grasp.model.base.GraspModel` in
        eval mode (autograd untouched: :meth:`~grasp.model.base.GraspModel.score` runs under
        ``torch.inference_mode``), its :class:`~grasp.experiments.config.RunConfig`, the
        ``Adjacency`` it scores on and the open :class:`kg.graph.KnowledgeGraph`.
    """
    import kg
    from grasp.experiments.checkpoint import CHECKPOINT, build, load_checkpoint
    from grasp.experiments.config import CONFIG, RunConfig
    from grasp.model.registry import MODELS
    from grasp.model.registry import get as model_info

    run_dir = Path(run_dir)
    if not (run_dir / CONFIG).is_file() or not (run_dir / CHECKPOINT).is_file():
        raise InferError(f"{run_dir}: not a trained run (needs {CONFIG} and {CHECKPOINT}; train one with `tog train -o {run_dir}`)")
    cfg = RunConfig.read(run_dir)
    info = model_info(cfg.model)
    if not info.trainable:
        raise InferError(f"{run_dir} holds the {info.title} baseline; use a trained model")
    spec = kg_spec if kg_spec is not None else cfg.kg
    g = kg.open(spec)
    adj = g.adjacency(cfg.variant.replace("+instances", ""), cfg.min_score)
    model, _ = build(cfg, adj)
    state = load_checkpoint(run_dir / CHECKPOINT)["model"]
    same_graph = state.get("_extra_state", {}).get("digest") == adj.digest
    if not same_graph:
        if info.graph_bound:
            usable = " or ".join(n for n, m in MODELS.items() if m.trainable and not m.graph_bound)
            raise InferError(f"{info.title} learns one embedding per graph node and cannot use a changed graph; "
                             f"use a {usable} run with --kg")
        if model.cfg.finetune_embeddings:
            raise InferError("this run fine-tuned its node embeddings; it needs the graph it was trained on")
        state = model.state_for_graph(state)  # the graph changed (an added class or task)
    try:
        model.load_state_dict(state)
    except RuntimeError as exc:
        raise InferError(f"{run_dir}: checkpoint does not fit the model ({str(exc).splitlines()[0]})") from None
    model.eval()
    return model, cfg, adj, g


def resolve_names(g, task: str, obj: str, spec: str | None) -> tuple[str, str]:
    from kg.errors import UnknownNodeError

    try:
        cls = g.resolve(obj, ("class",))
    except UnknownNodeError as exc:
        where = f"--kg {spec}" if spec else "--kg my.ttl"
        raise InferError(
            f"{exc}. To grasp a class the graph lacks, add it: `tog --kg my.ttl kg init` (once), "
            f"`tog --kg my.ttl kg add-class {obj}`, optionally `kg link`, then run infer with {where}"
        ) from None
    return g.resolve(task, ("task",)), cls


def infer(cloud, task: str, obj: str, *, run_dir: str | Path | None = None, kg_spec: str | None = None,
          object_index: int | None = None, bbox=None, voxel: float | None = None, remove_table: bool = True,
          scale: float = 1.0, n_candidates: int = N_CANDIDATES, n_scored: int = N_SCORED, seed: int = 0,
          progress: bool = True, viewpoint=None) -> Inference:
    """Run the pipeline on ``cloud``: a path (.ply, .pcd, .xyz, .npy) or an ``(N, 3|6)`` array (metres).

    ``run_dir`` is a ``tog train`` folder (default: :func:`ensure_default_model`); ``task`` and
    ``obj`` are names or unambiguous labels of the graph ``kg_spec`` names (default: the run's).
    Returns an :class:`Inference`: the ``n_scored`` candidates (fewer if the sampler found fewer)
    as ``(K, 4, 4)`` poses in the input frame with their ``(K,)`` scores in [0, 1], best first,
    the resolved task and class names, the segmented object, seconds per stage, the model and
    graph used and any warnings. Bad input raises :class:`~kg.errors.TogError` (one line).
    Candidates come from :func:`grasp.candidates.tabletop_candidates` (table-aware sampling, kept for
    coverage); ``viewpoint``: the camera centre(s) ``(3,)``/``(V, 3)`` in the cloud's frame, if known.
    """
    from grasp import scene
    from grasp.candidates import tabletop_candidates

    t = {}
    warnings: list[str] = []
    t0 = time.perf_counter()
    pts = scene.load_cloud(cloud) if isinstance(cloud, (str, Path)) else scene.validate_cloud(np.asarray(cloud, float))
    pts = pts.copy()
    pts[:, :3] *= scale
    extent = float(np.linalg.norm(np.ptp(pts[:, :3], axis=0)))
    if extent > MILLIMETRE_EXTENT:
        raise InferError(f"the capture is {extent:.0f} units across: it looks like millimetres; clouds must be in "
                         "metres (pass --scale 0.001)")
    t["load"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    run_dir = Path(run_dir) if run_dir else ensure_default_model(progress)
    model, cfg, adj, g = load_model(run_dir, kg_spec)
    task_name, cls = resolve_names(g, task, obj, kg_spec)
    t["model"] = time.perf_counter() - t0

    found = tabletop_candidates(pts, n_candidates=n_candidates, n_kept=n_scored, seed=seed, voxel=voxel,
                                remove_table=remove_table, index=object_index, bbox=bbox, viewpoint=viewpoint)
    obj_cloud, candidates = found.object_cloud, found.poses
    t.update(found.timings)
    warnings += found.warnings

    t0 = time.perf_counter()
    if found.plane is None and model.cfg.support_features:
        warnings.append("no table plane: the model's support features take the input's +z as up")
    scores = model.score(obj_cloud, candidates, task_name, cls, seed=seed, up=found.up)
    t["scoring"] = time.perf_counter() - t0
    order = np.argsort(-scores, kind="stable")
    return Inference(
        poses=candidates[order], scores=scores[order], task=task_name, object_class=cls, object_cloud=obj_cloud,
        timings=t, warnings=warnings,
        model={"run": str(run_dir), "kind": cfg.model, "preset": cfg.preset, "variant": cfg.variant},
        graph={"variant": adj.variant, "nodes": adj.num_nodes, "edges": adj.num_edges, "digest": adj.digest,
               "spec": kg_spec or cfg.kg or "shipped"},
    )


def write_outputs(res: Inference, out_dir: str | Path, render: bool = True) -> dict:
    """Write ``grasps.json`` (ranked poses, scores, task, class, model and graph), ``grasps.npy``
    (``(K, 4, 4)``) and, with ``render``, ``view.png`` into ``out_dir`` (each file atomically).
    Returns ``{"json": path, "npy": path[, "png": path, "renderer": backend name]}``."""
    from grasp.render import render_grasps
    from kg.files import atomic_open, atomic_write

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_open(out / "grasps.npy", "wb") as fh:
        np.save(fh, res.poses)
    doc = {
        "task": res.task, "object_class": res.object_class, "frame": "input",
        "grasps": [{"rank": i + 1, "score": float(s), "pose": p.tolist()} for i, (p, s) in enumerate(zip(res.poses, res.scores))],
        "model": res.model, "graph": res.graph, "timings_s": {k: round(v, 4) for k, v in res.timings.items()},
        "warnings": res.warnings,
    }
    atomic_write(out / "grasps.json", json.dumps(doc, indent=1))
    files = {"json": str(out / "grasps.json"), "npy": str(out / "grasps.npy")}
    if render:
        files["png"] = str(out / "view.png")
        files["renderer"] = render_grasps(res.object_cloud, res.poses, out / "view.png", scores=res.scores,
                                          highlight=0)
    return files
