"""One training run: build the graph and model, train with checkpoints, evaluate on the test fold.

Run folder::

    config.json        the RunConfig (a folder holds one run; a different config is refused)
    checkpoint.pt      model + optimiser + epoch, written atomically after every epoch
    predictions.tsv    test predictions: obj, grasp, task, synset, label, score
    metrics.json       per-run mAPs and the record of every input (data, graph, code, libraries)

A run killed at any point restarts from its last checkpoint and ends with the same model as an
uninterrupted run (all randomness is seeded per epoch and per sample). Building the model and
saving / loading checkpoints live in :mod:`grasp.experiments.checkpoint` (shared with inference);
every file of the folder is written atomically.
"""
from __future__ import annotations

import copy
import json
import platform
import subprocess
import time
from pathlib import Path

import torch
import torch.utils.deterministic

from grasp import hold
from grasp.data.taskgrasp import Sample, TaskGraspData
from grasp.experiments import distributed
from grasp.experiments.checkpoint import CHECKPOINT, build, load_checkpoint, save_checkpoint
from grasp.experiments.config import CONFIG, RunConfig, read_json
from grasp.experiments.discrimination import discrimination
from grasp.experiments.errors import RunError
from grasp.experiments.metrics import summary
from grasp.experiments.samples import Inputs, epoch_order, group_items, sample_seed
from grasp.heap import keep_freed_memory
from grasp.model.registry import get as model_info
from kg.files import atomic_write


def write_json(path: Path, doc) -> None:
    """``doc`` as indented JSON, written atomically."""
    atomic_write(path, json.dumps(doc, indent=2, default=str))


def git_commit() -> str | None:
    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                           cwd=Path(__file__).resolve().parents[2])
        return r.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def versions() -> dict:
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ("torch", "numpy", "scikit-learn", "networkx", "rdflib", "open3d-cpu", "open3d"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    return out


def dataset_identity(data: TaskGraspData) -> dict:
    import hashlib

    h = hashlib.sha256()
    for name in ("task1_results.txt", "task2_results.txt"):
        h.update((data.root / name).read_bytes())
    side = data.root.parent / "synthetic" / "dataset.json"
    doc = {"root": str(data.root), "labels_sha256": h.hexdigest()[:16], "objects": len(data.synsets)}
    if side.is_file():
        doc["procedural"] = json.loads(side.read_text())
    return doc


# ---------------------------------------------------------------- graph

def heldout_categories(fold: dict[str, list[Sample]], cfg: RunConfig, data: TaskGraspData) -> set[str]:
    from grasp.data.splits import category

    return {category(s, cfg.split, data) for s in fold["test"]}


def build_graph(cfg: RunConfig, data: TaskGraspData, fold: dict[str, list[Sample]]):
    """The adjacency the model sees; with ``heldout_edges="train"`` the Used-For edges of the
    held-out classes (class split) or tasks (task split) are removed first."""
    import kg
    from kg.adjacency import adjacency

    g = kg.open(cfg.kg)
    if "instances" in cfg.variant:
        g = g.with_instances(data.root)
    view = g.view(cfg.variant, cfg.min_score)
    removed = 0
    if cfg.heldout_edges == "train" and cfg.split in ("class", "task"):
        held = heldout_categories(fold, cfg, data)
        view = view.copy()
        for key, e in list(view.edges.items()):
            if e.relation == "used_for" and ((cfg.split == "class" and e.head in held) or
                                             (cfg.split == "task" and e.tail in held)):
                del view.edges[key]
                removed += 1
    return adjacency(view, cfg.variant, cfg.min_score), removed


def missing_from_graph(adj, data: TaskGraspData, samples: list[Sample]) -> list[str]:
    names = set(adj.names)
    need = {data.synsets[s.obj] for s in samples} | {s.task for s in samples}
    return sorted(need - names)


# ---------------------------------------------------------------- the run

def run(cfg: RunConfig, out: str | Path, *, progress: bool = True, data: TaskGraspData | None = None,
        inputs_class: type[Inputs] = Inputs) -> dict:
    """Train (or resume) and evaluate one run; returns its metrics document. ``inputs_class``: the
    encoder inputs (a subclass of :class:`Inputs` adds per-point channels: the part oracle of
    :mod:`grasp.experiments.oracle`): its name is written beside the configuration (``inputs.txt``;
    none for the default) and a folder holding a run of other inputs is refused."""
    cfg.validate()
    out = Path(out)
    keep_freed_memory()  # each step reuses the last one's memory instead of page-faulting afresh (grasp.heap)
    world = distributed.init()
    threads, deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    fill = torch.utils.deterministic.fill_uninitialized_memory
    # the same numbers on any machine: a fixed thread count (reductions are split per thread) and
    # deterministic kernels (some multi-threaded CPU kernels add in a racing order otherwise)
    torch.set_num_threads(cfg.threads)
    torch.use_deterministic_algorithms(True, warn_only=True)
    # ... but no NaN-filling of every new tensor (a debugging aid of deterministic mode that costs a
    # tenth of a training step; nothing here reads memory it has not written, tests/experiments check
    # that two runs agree byte for byte)
    torch.utils.deterministic.fill_uninitialized_memory = False
    try:
        return _run(cfg, out, world, progress, data, inputs_class)
    finally:
        torch.set_num_threads(threads)
        torch.use_deterministic_algorithms(deterministic)
        torch.utils.deterministic.fill_uninitialized_memory = fill
        distributed.finish(world)


def _run(cfg: RunConfig, out: Path, world, progress: bool, data: TaskGraspData | None,
         inputs_class: type[Inputs], member: bool = False) -> dict:
    """The body of :func:`run` in a process already set up (threads, determinism, process group);
    ``member``: the run is a member of an ensemble run (its end is announced as such)."""
    from grasp.data import procedural, splits

    out.mkdir(parents=True, exist_ok=True)
    cfg_path, marker, name = out / CONFIG, out / INPUTS, _inputs_name(inputs_class)
    if cfg_path.is_file():
        old = RunConfig.read(out)
        if old != cfg:
            raise RunError(f"{out} holds a different run ({old.name}); use another folder")
        held = marker.read_text(encoding="utf-8").strip() if marker.is_file() else None
        if held != name:
            raise RunError(f"{out} holds a run with other inputs ({held or 'the default'}); use another folder")
    elif world.main:
        if name:
            atomic_write(marker, name + "\n")
        write_json(cfg_path, cfg.to_json())
    if (out / "metrics.json").is_file():
        return read_json(out / "metrics.json")

    data = data or procedural.ensure(cfg.data, progress=progress and world.main)
    folds = splits.folds_of(data, cfg.split, cfg.split_seed, cfg.stage1_negatives)
    fold = folds[cfg.fold]
    adj, removed = build_graph(cfg, data, fold)
    gone = missing_from_graph(adj, data, fold["train"] + fold["test"])
    if gone:
        raise RunError(f"graph variant {cfg.variant!r} lacks {', '.join(gone[:5])} (needed by the data); "
                       "add them with `tog kg add-class` / `add-task`")
    train = fold["train"]
    t0 = time.time()
    epochs_done, curve, members = 0, [], None
    if not model_info(cfg.model).network:  # the geometry probe: features + gradient boosting
        if not world.main:
            return {}
        rows, mcfg = _probe(cfg, data, fold)
        epochs_done = 1
        train_s = time.time() - t0
    else:
        model, mcfg = build(cfg, adj, point_channels=inputs_class.point_channels)
        model.to(world.device)
        inputs = inputs_class(data, model)
        if cfg.members > 1:
            members = _train_members(cfg, model, out, world, progress, data, inputs_class)
            epochs_done = sum(m["epochs"] for m in members)
        elif model_info(cfg.model).trainable and cfg.epochs > 0:
            epochs_done, curve = _train(cfg, model, inputs, train, out, world, progress,
                                        validation_samples(data, fold, cfg.val_grasps))
        train_s = time.time() - t0
        if not world.main:
            return {}
        rows = evaluate(cfg, model, inputs, fold["test"], progress)
    _write_predictions(out / "predictions.tsv", rows)
    doc = {
        "run": cfg.name, "config": cfg.to_json(),
        "metrics": summary(rows)["mAP"],
        "discrimination": discrimination(rows),
        "train": {"samples_available": len(train), "epochs": epochs_done, "seconds": round(train_s, 1),
                  "curve": curve, "best_epoch": _best_epoch(curve),
                  "device": str(world.device), "processes": world.size},
        "test": {"samples": len(rows), "positives": int(sum(r["label"] for r in rows))},
        "graph": {"variant": adj.variant, "nodes": adj.num_nodes, "edges": adj.num_edges, "digest": adj.digest,
                  "heldout_edges": cfg.heldout_edges, "used_for_edges_removed": removed, "kg": cfg.kg},
        "data": dataset_identity(data),
        "model_config": _jsonable(mcfg),
        "code": {"git_commit": git_commit()}, "versions": versions(),
    }
    if members is not None:
        doc["train"]["members"] = members
    if _inputs_name(inputs_class):
        doc["inputs"] = _inputs_name(inputs_class)
    write_json(out / "metrics.json", doc)
    hold.reached("member" if member else "run")
    return doc


MEMBERS = "members"  # in an ensemble's run folder: member k's run folder is members/<k>/


def _train_members(cfg: RunConfig, model, out: Path, world, progress: bool, data: TaskGraspData,
                   inputs_class: type[Inputs]) -> list[dict]:
    """Train (or resume) each member of an ensemble run as a run of its own, seed ``cfg.seed + k``
    in ``out/members/<k>/``, load its kept weights into ``model.members[k]`` and save the ensemble's
    checkpoint; what each member's run recorded (seed, epochs, kept epoch, seconds, test AUCs)."""
    from dataclasses import replace

    docs = []
    for k, member in enumerate(model.members):
        mcfg = replace(cfg, members=1, seed=cfg.seed + k)
        mdir = out / MEMBERS / str(k)
        doc = _run(mcfg, mdir, world, progress, data, inputs_class, member=True)
        if world.main:
            member.load_state_dict(load_checkpoint(mdir / CHECKPOINT)["model"])
            tr = doc["train"]
            docs.append({"seed": mcfg.seed, "epochs": tr["epochs"], "best_epoch": tr["best_epoch"],
                         "seconds": tr["seconds"], "curve": tr["curve"],
                         **{m: doc["discrimination"][m]["auc"] for m in ("within_task", "same_grasp")}})
    if world.main:
        save_checkpoint(out / CHECKPOINT, {"model": model.state_dict(), "epoch": sum(d["epochs"] for d in docs),
                                           "config": cfg.to_json(), "curve": [], "best": None})
    return docs


INPUTS = "inputs.txt"  # in a run folder: the encoder inputs' class when not the default


def _inputs_name(inputs_class: type[Inputs]) -> str | None:
    """What a run folder records of its inputs: None for the default ones."""
    return None if inputs_class is Inputs else f"{inputs_class.__module__}.{inputs_class.__qualname__}"


def _jsonable(obj):
    from dataclasses import asdict, is_dataclass

    return asdict(obj) if is_dataclass(obj) else obj


def _probe(cfg: RunConfig, data: TaskGraspData, fold: dict) -> tuple[list[dict], dict]:
    """Fit the geometry probe on the training samples; ``(rows of the test samples, its settings)``."""
    from grasp.model.probe import GeometryProbe

    probe = GeometryProbe(data, set(data.synsets.values()), data.tasks, seed=cfg.seed).fit(fold["train"])
    test = fold["test"]
    score = probe.predict(test)
    rows = [{"obj": s.obj, "grasp": s.grasp_id, "task": s.task, "synset": data.synsets[s.obj], "label": s.label,
             "score": float(p)} for s, p in zip(test, score)]
    return rows, probe.settings()


def validation_samples(data: TaskGraspData, fold: dict, limit: int | None = None) -> list[Sample]:
    """The fold's validation samples with a Stage-2 label (early stopping is judged on these): of
    at most ``limit`` annotated grasps (a fixed, seeded subset, each grasp with all its tasks)."""
    import numpy as np

    val = [s for s in fold.get("val", []) if (s.obj, s.grasp_id, s.task) in data.stage2]
    keys = sorted({(s.obj, s.grasp_id) for s in val})
    if limit is None or len(keys) <= limit:
        return val
    keep = {keys[i] for i in np.random.default_rng(0).choice(len(keys), size=limit, replace=False)}
    return [s for s in val if (s.obj, s.grasp_id) in keep]


def _val_point(cfg: RunConfig, model, inputs: Inputs, val: list[Sample]) -> dict:
    """Validation AUCs of the model as it is and ``score``, what early stopping follows: their mean,
    weighted by the objects behind each (``cfg.val_weights="objects"``) or not (``"even"``)."""
    d = discrimination(evaluate(cfg, model, inputs, val, progress=False), n_boot=0)
    return {"within_task": d["within_task"]["auc"], "same_grasp": d["same_grasp"]["auc"],
            "objects": [d["within_task"]["objects"], d["same_grasp"]["objects"]], "score": val_score(d, cfg.val_weights)}


def val_score(d: dict, weights: str = "objects") -> float:
    """One number from :func:`discrimination`'s two AUCs (NaN ones, a metric without groups, are
    left out): weighted by the number of objects with groups of each kind, or evenly."""
    parts = [(d[m]["auc"], d[m]["objects"] if weights == "objects" else 1) for m in ("within_task", "same_grasp")]
    parts = [(a, w) for a, w in parts if a == a and w > 0]
    total = sum(w for _, w in parts)
    return sum(a * w for a, w in parts) / total if total else float("nan")


def _best_epoch(curve: list[dict]) -> int | None:
    """The epoch whose model was kept (first of the best validation score); None without a curve."""
    scored = [p for p in curve if p["score"] == p["score"]]
    return max(scored, key=lambda p: (p["score"], -p["epoch"]))["epoch"] if scored else None


def _train(cfg: RunConfig, model, inputs: Inputs, train_samples: list[Sample], out: Path, world, progress: bool,
           val: list[Sample] | None = None) -> tuple[int, list[dict]]:
    """Train to ``cfg.epochs`` (or until ``cfg.patience`` epochs pass without a better validation
    score, but not before ``cfg.min_epochs``, keeping the best epoch's weights); ``(epochs run, validation curve)``."""
    from tqdm import tqdm

    train = group_items(train_samples)
    if hasattr(model, "observe"):  # nodes of the training data; the others borrow from them (transfer="graph")
        model.observe({s.task for s in train_samples} | {inputs.data.synsets[s.obj] for s in train_samples})
    ckpt = out / CHECKPOINT
    trainable = model
    if world.size > 1:
        distributed.convert_batchnorm(model)
        trainable = torch.nn.parallel.DistributedDataParallel(_Grouped(model), broadcast_buffers=False)
    opt = model.optimizer()
    if cfg.optimizer == "sgd":
        opt = torch.optim.SGD([p for p in model.parameters() if p.requires_grad], lr=opt.param_groups[0]["lr"],
                              momentum=0.9)
    ema = None
    if cfg.ema is not None:  # a running average of the weights (and BatchNorm statistics) is what is validated and kept
        ema = torch.optim.swa_utils.AveragedModel(model, multi_avg_fn=torch.optim.swa_utils.get_ema_multi_avg_fn(cfg.ema),
                                                  use_buffers=True)
    start, curve, best = 0, [], None
    if ckpt.is_file():
        state = load_checkpoint(ckpt)
        if state.get("config") != cfg.to_json():
            raise RunError(f"{ckpt} belongs to another run configuration")
        model.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        if ema is not None:
            ema.load_state_dict(state["ema"])
        start = int(state["epoch"])
        curve = [dict(p) for p in state.get("curve", [])]
        best = state.get("best")
        if best is not None and cfg.patience is not None and start - int(best["epoch"]) >= cfg.patience \
                and start >= cfg.min_epochs:
            start = cfg.epochs  # it had already stopped early
    B = cfg.batch_size
    if B % world.size:
        raise RunError(f"batch size {B} must be divisible by the {world.size} processes")
    per = B // world.size
    for epoch in range(start, cfg.epochs):
        model.train()
        order = epoch_order(len(train), cfg.seed, epoch, cfg.train_samples)
        n_batches = len(order) // B  # drop the last partial batch: every process gets `per` samples
        bar = tqdm(range(n_batches), desc=f"{cfg.name} epoch {epoch + 1}/{cfg.epochs}", unit="batch",
                   disable=not (progress and world.main), leave=False)
        total = 0.0
        for b in bar:
            global_idx = order[b * B:(b + 1) * B]
            idx = global_idx[world.rank * per:(world.rank + 1) * per]
            items = [train[i] for i in idx]
            seeds = [sample_seed(cfg.seed, epoch + 1, int(i)) for i in idx]
            pts, grp, t, c, y = (x.to(world.device) for x in inputs.batch(items, seeds, True, cfg.tasks_per_grasp))
            k = cfg.tasks_per_grasp or 10**9
            n_pairs = sum(min(len(train[i].tasks), k) for i in global_idx)  # of the whole global batch
            opt.zero_grad(set_to_none=True)
            with torch.autocast(world.device.type, dtype=torch.bfloat16, enabled=cfg.precision == "bf16"):
                logits = trainable(pts, grp, t, c) if world.size > 1 else model.forward_grouped(pts, grp, t, c)
            # mean over the pairs of the global batch; DDP averages over processes, hence * size
            loss = torch.nn.functional.binary_cross_entropy_with_logits(logits.float(), y, reduction="sum") \
                * (world.size / n_pairs)
            loss.backward()
            opt.step()
            if ema is not None:
                ema.update_parameters(model)
            total += loss.item()
            bar.set_postfix(loss=f"{total / (b + 1):.3f}")
        bar.close()
        stop = False
        judged = model if ema is None else ema.module
        if cfg.patience is not None and val and world.main:
            point = {"epoch": epoch + 1, "train_loss": total / max(n_batches, 1), **_val_point(cfg, judged, inputs, val)}
            curve.append(point)
            if best is None or point["score"] > best["score"]:
                best = {"epoch": epoch + 1, "score": point["score"], "model": copy.deepcopy(judged.state_dict())}
            stop = epoch + 1 - int(best["epoch"]) >= cfg.patience and epoch + 1 >= cfg.min_epochs
        if world.main:
            save_checkpoint(ckpt, {"model": model.state_dict(), "optimizer": opt.state_dict(),
                                   "epoch": epoch + 1, "config": cfg.to_json(), "curve": curve, "best": best,
                                   **({"ema": ema.state_dict()} if ema is not None else {})})
            hold.reached("checkpoint")
        if world.size > 1:
            flag = torch.tensor([1.0 if stop else 0.0], device=world.device)
            torch.distributed.broadcast(flag, 0)  # every process stops with the main one
            stop = bool(flag.item())
        if stop:
            break
    done = curve[-1]["epoch"] if curve else cfg.epochs
    if best is None and ema is not None:
        best = {"epoch": done, "score": None, "model": copy.deepcopy(ema.module.state_dict())}
    if best is not None:
        model.load_state_dict(best["model"])
        if world.main:  # the checkpoint's model is the kept one (what `tog infer` loads); nothing is left to resume
            save_checkpoint(ckpt, {"model": best["model"], "optimizer": opt.state_dict(), "epoch": done,
                                   "config": cfg.to_json(), "curve": curve, "best": best})
    return done, curve


class _Grouped(torch.nn.Module):
    """DDP calls ``forward``; this routes it to the model's grouped forward."""

    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, points, group, task_idx, class_idx):
        return self.model.forward_grouped(points, group, task_idx, class_idx)


@torch.inference_mode()
def evaluate(cfg: RunConfig, model, inputs: Inputs, test: list[Sample], progress: bool = True) -> list[dict]:
    """Scores of every test sample (random baseline: one row set per seed, averaged in the study)."""
    from tqdm import tqdm

    model.eval()
    items = group_items(test)
    dev = next((p.device for p in model.parameters()), torch.device("cpu"))
    rows = []
    step = 32
    for i in tqdm(range(0, len(items), step), desc=f"{cfg.name} eval", unit="batch", disable=not progress, leave=False):
        chunk = items[i:i + step]
        pts, grp, t, c, _ = inputs.batch(chunk, [cfg.eval_points_seed] * len(chunk), augment=False)
        score = torch.sigmoid(model.forward_grouped(pts.to(dev), grp.to(dev), t.to(dev), c.to(dev))).float().cpu().numpy()
        k = 0
        for it in chunk:
            for task, label in zip(it.tasks, it.labels):
                rows.append({"obj": it.obj, "grasp": it.grasp_id, "task": task, "synset": inputs.data.synsets[it.obj],
                             "label": int(label), "score": float(score[k])})
                k += 1
    return rows


def _write_predictions(path: Path, rows: list[dict]) -> None:
    lines = ["obj\tgrasp\ttask\tsynset\tlabel\tscore"]
    lines += [f"{r['obj']}\t{r['grasp']}\t{r['task']}\t{r['synset']}\t{r['label']}\t{r['score']:.6f}" for r in rows]
    atomic_write(path, "\n".join(lines) + "\n")


def read_predictions(path: Path) -> list[dict]:
    """The rows written by a run's evaluation (``predictions.tsv``); :class:`RunError` if malformed."""
    rows = []
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise RunError(f"{path}: no such file (the run has not been evaluated)") from None
    for n, line in enumerate(lines[1:], 2):
        try:
            o, g, t, syn, lab, sc = line.split("\t")
            rows.append({"obj": o, "grasp": int(g), "task": t, "synset": syn, "label": int(lab), "score": float(sc)})
        except ValueError:
            raise RunError(f"{path}:{n}: expected obj, grasp, task, synset, label, score; got {line!r}") from None
    return rows
