"""A study: many runs (models x graph variants x held-out settings x folds), then pooled results.

``tog ablate`` with no options runs :data:`DEFAULT` on the embedded dataset. Finished runs are
never redone: a study that is killed and started again continues with the first unfinished run.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from grasp.experiments import discrimination
from grasp.experiments.config import (CONFIG, STUDY_ABLATION_SPLITS, STUDY_ENSEMBLE_MODELS, STUDY_ENSEMBLE_SPLITS,
                                      STUDY_EPOCHS, STUDY_MEMBERS, STUDY_POINTS, STUDY_SPLITS, STUDY_VARIANTS, RunConfig, read_json)
from grasp.experiments.errors import RunError
from grasp.experiments.metrics import LEVELS, summary
from grasp.experiments.train import MEMBERS, read_predictions, run, write_json
from grasp.model.registry import default_study
from grasp.model.registry import get as model_info

RANDOM_SEEDS = 5  # the Random baseline is the mean over this many seeds (the paper)
HELD_LEVEL = {"instance": "instance", "class": "class", "task": "task"}


@dataclass(frozen=True)
class StudyConfig:
    models: tuple[str, ...] = default_study()  # names of grasp.model.registry.MODELS
    # graph variants: models with graph_ablation (GCNGrasp) run on each, the others on the first
    variants: tuple[str, ...] = STUDY_VARIANTS
    splits: tuple[str, ...] = STUDY_SPLITS
    # held-out settings on which the graph ablation (variants after the first) is run; the others
    # run every model on the first variant only
    ablation_splits: tuple[str, ...] = STUDY_ABLATION_SPLITS
    folds: tuple[int, ...] = (0, 1, 2, 3)
    # seeds of every learned model's runs, each a full set of folds; the tables average over them
    # (empty: run.seed alone). Random always runs RANDOM_SEEDS seeds.
    seeds: tuple[int, ...] = ()
    # deep ensembles (RunConfig.members): each of ensemble_models on the first graph variant and the
    # ensemble_splits runs as an ensemble of this many models; the tables give it a row of its own beside
    # its member 0, which is the single model (1: no ensembles)
    members: int = STUDY_MEMBERS
    ensemble_models: tuple[str, ...] = STUDY_ENSEMBLE_MODELS
    ensemble_splits: tuple[str, ...] = STUDY_ENSEMBLE_SPLITS
    # everything else of each run (a study trains in bf16 where the CPU has it natively, study_precision, and
    # the `fast` recipe with STUDY_POINTS)
    run: RunConfig = field(default_factory=lambda: RunConfig(epochs=STUDY_EPOCHS, precision=study_precision(),
                                                             points=STUDY_POINTS.get(RunConfig.preset)))

    def plan(self) -> list[RunConfig]:
        runs = []
        for split in self.splits:
            for model in self.models:
                info = model_info(model)
                ablated = info.graph_ablation and split in self.ablation_splits
                variants = self.variants if ablated else self.variants[:1]
                seeds = range(RANDOM_SEEDS) if info.seed_averaged else (self.seeds or (self.run.seed,))
                for variant in variants:
                    ensemble = (info.name in self.ensemble_models and split in self.ensemble_splits
                                and variant == self.variants[0] and info.trainable and info.network)
                    for fold in self.folds:
                        for seed in seeds:
                            runs.append(replace(self.run, model=info.name, variant=variant, split=split, fold=fold,
                                                seed=seed, transfer=self.run.transfer if info.name == "gcngrasp" else None,
                                                precision=self.run.precision if info.trainable and info.network else "fp32",
                                                points=self.run.points if info.trainable and info.network else None,
                                                members=self.members if ensemble else 1).validate())
        return runs

    def to_json(self) -> dict:
        d = asdict(self)
        d["run"] = self.run.to_json()
        return d


def study_precision() -> str:
    """The default study's :attr:`RunConfig.precision`: ``"bf16"`` where this machine's CPU does
    bfloat16 matrix products natively (AVX512-BF16 or AMX: a `fast` training step 1.7x faster on
    the 2-core AMD EPYC VM, see the README), else ``"fp32"`` (emulated bf16 is slower than fp32).
    The runs' records say which one they were trained with."""
    import torch

    cpu = torch.cpu
    native = any(getattr(cpu, f, lambda: False)() for f in ("_is_avx512_bf16_supported", "_is_amx_tile_supported"))
    return "bf16" if native else "fp32"


DEFAULT = StudyConfig()


def run_study(study: StudyConfig, out: str | Path, *, progress: bool = True, jobs: int = 1) -> dict:
    """Run every unfinished run of ``study`` into ``out/runs/`` and aggregate them.

    ``jobs`` > 1 runs that many runs at once, each in its own process with ``RunConfig.threads``
    threads: on a small machine two one-thread runs do more work than one two-thread run, and every
    run's result is the same either way (each is seeded and deterministic on its own)."""
    from tqdm import tqdm

    from grasp.data import procedural

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plan = study.plan()
    write_json(out / "study.json", {"study": study.to_json(), "runs": [r.name for r in plan]})
    data = procedural.ensure(study.run.data, progress=progress)
    for cfg in plan:  # a folder of an earlier study with other settings must not lend it its results
        if (out / "runs" / cfg.name / CONFIG).is_file() and RunConfig.read(out / "runs" / cfg.name) != cfg:
            raise RunError(f"{out / 'runs' / cfg.name} holds a run of other settings (an earlier study?); "
                           f"use another folder (-o) or remove {out / 'runs'}")
    todo = [cfg for cfg in plan if not (out / "runs" / cfg.name / "metrics.json").is_file()]
    bar = tqdm(total=len(plan), initial=len(plan) - len(todo), desc="study", unit="run", disable=not progress)
    if jobs <= 1 or len(todo) <= 1:
        for cfg in todo:
            bar.set_postfix_str(cfg.name)
            run(cfg, out / "runs" / cfg.name, progress=progress, data=data)
            bar.update()
    else:
        import multiprocessing
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        # spawn, not fork: a forked child inherits the parent's OpenMP thread pool in a broken state
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            pending = {pool.submit(_run_in_worker, cfg, str(out / "runs" / cfg.name), study.run.data) for cfg in todo}
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)  # the bar moves with every run
                for f in done:
                    if f.exception() is not None:
                        for p in pending:
                            p.cancel()
                        raise f.exception()
                    bar.update()
    bar.close()
    results = aggregate(out)
    write_json(out / "results.json", results)
    return results


_WORKER_DATA: dict = {}


def _run_in_worker(cfg: RunConfig, out: str, data_dir: str | None) -> str:
    """One run in a study's worker process (the dataset is loaded once per worker)."""
    from grasp.data import procedural

    if data_dir not in _WORKER_DATA:
        _WORKER_DATA[data_dir] = procedural.ensure(data_dir, progress=False)
    run(cfg, out, progress=False, data=_WORKER_DATA[data_dir])
    return cfg.name


def _finished_runs(out: Path) -> list[Path]:
    """The ``metrics.json`` of every finished run of a study folder, and of member 0 of each ensemble
    (the single model of that configuration: a row of its own unless the study ran that one itself)."""
    top = sorted((out / "runs").glob("*/metrics.json"))
    names = {p.parent.name for p in top}
    firsts = []
    for p in top:
        first = p.parent / MEMBERS / "0" / "metrics.json"
        if first.is_file() and RunConfig.from_json(read_json(first)["config"]).name not in names:
            firsts.append(first)
    return top + firsts


def aggregate(out: str | Path) -> dict:
    """Pool each (model, members, variant, split) over folds; Random: mean over seeds. Mean and spread."""
    out = Path(out)
    groups: dict[tuple, dict[int, list]] = {}
    meta: dict[tuple, dict] = {}
    split_seeds: dict[tuple, set] = {}
    for mpath in _finished_runs(out):
        doc = read_json(mpath)
        c = RunConfig.from_json(doc["config"])
        key = (c.model, c.members, c.variant, c.split)
        split_seeds.setdefault(key, set()).add(c.split_seed)
        if len(split_seeds[key]) > 1:
            raise RunError(f"{out / 'runs'} holds {c.model} runs of {c.split} with split seeds "
                           f"{' and '.join(map(str, sorted(split_seeds[key])))}: one fold assignment per study folder")
        groups.setdefault(key, {}).setdefault(c.seed, []).append((c.fold, mpath.parent / "predictions.tsv", doc))
        meta.setdefault(key, {"graph": {k: doc["graph"][k] for k in ("variant", "nodes", "edges", "digest")},
                              "heldout_edges": doc["graph"]["heldout_edges"], "data": doc["data"],
                              "git_commit": doc["code"]["git_commit"]})
    rows = []
    for (model, members, variant, split), by_seed in sorted(groups.items()):
        pooled, per_fold, disc, disc_folds = [], [], [], []
        folds_seen = set()
        for seed, runs in sorted(by_seed.items()):
            run_rows = [read_predictions(p) for _, p, _ in runs]
            preds = [r for rows in run_rows for r in rows]
            pooled.append(summary(preds))
            disc.append(discrimination.pooled(run_rows))
            disc_folds += [discrimination.discrimination(rows, n_boot=0) for rows in run_rows]
            per_fold += [d["metrics"] for _, _, d in runs]
            folds_seen |= {f for f, _, _ in runs}
        key = (model, members, variant, split)
        entry = {"model": model, "members": members, "variant": variant, "split": split, "folds": sorted(folds_seen),
                 "seeds": sorted(by_seed), "split_seed": min(split_seeds[key]), **meta[key]}
        for level in LEVELS:
            vals = [s["mAP"][level]["mAP"] for s in pooled]
            fold_vals = [m[level]["mAP"] for m in per_fold]
            entry[level] = {
                "mAP": float(np.mean(vals)),
                "spread_seeds": float(np.std(vals)) if len(vals) > 1 else 0.0,
                "spread_folds": float(np.std(fold_vals)) if len(fold_vals) > 1 else 0.0,
                "left_out": pooled[0]["mAP"][level]["left_out"],
                "categories": pooled[0]["mAP"][level]["categories"],
            }
        entry["ap"] = {level: _mean_ap([s["ap"][level] for s in pooled]) for level in LEVELS}
        entry["discrimination"] = {m: _mean_auc([d[m] for d in disc], [d[m]["auc"] for d in disc_folds])
                                   for m in discrimination.METRICS}
        entry["epochs"] = [d["train"]["epochs"] for r in by_seed.values() for _, _, d in r]
        rows.append(entry)
    return {"results": rows}


def _mean_ap(per_seed: list[dict]) -> dict:
    keys = sorted(set().union(*per_seed))
    return {k: float(np.mean([d[k] for d in per_seed if k in d])) for k in keys}


def _mean_auc(per_seed: list[dict], per_run: list[float]) -> dict:
    """One discrimination figure of a study row: AUC and CI bounds averaged over seeds (Random),
    spread = std of the per-fold (per-run) AUCs."""
    vals = [v for v in per_run if v == v]
    return {"auc": float(np.mean([d["auc"] for d in per_seed])),
            "ci": [float(np.mean([d["ci"][i] for d in per_seed])) for i in (0, 1)],
            "groups": per_seed[0]["groups"], "objects": per_seed[0]["objects"],
            "spread_folds": float(np.std(vals)) if len(vals) > 1 else 0.0}
