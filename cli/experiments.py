"""``tog train | eval | ablate | report``: the paper's experiments and graph ablations."""
from __future__ import annotations

import click

from cli.common import emit_json, handle_errors
from cli.options import (augment_option, data_option, fusion_option, json_option, kg_spec, min_score_option,
                         model_preset_option, patience_option, quiet_option, seed_option, variant_option)
from grasp.experiments.config import (SPLITS, STUDY_ABLATION_SPLITS, STUDY_ENSEMBLE_SPLITS, STUDY_EPOCHS, STUDY_MEMBERS, STUDY_POINTS,
                                      STUDY_SPLITS, STUDY_VARIANTS, NODE_TEXTS, PRECISIONS, VAL_WEIGHTS,
                                      RunConfig)
from grasp.model.config import TRANSFERS
from grasp.model.registry import MODELS, default_study


def _names(ctx, param, text: str) -> tuple[str, ...]:
    """``a,b, c`` -> ``("a", "b", "c")``."""
    return tuple(v.strip() for v in text.split(",") if v.strip())


def _numbers(text: str, what: str) -> tuple[int, ...]:
    """``0-2,3`` -> ``(0, 1, 2, 3)`` (distinct, in order of first mention)."""
    out = []
    for part in text.split(","):
        a, _, b = part.strip().partition("-")
        try:
            lo, hi = int(a), int(b or a)
        except ValueError:
            raise click.BadParameter(f"{text!r}: expected {what} numbers and ranges like 0-3 or 0,2") from None
        if lo < 0 or hi < lo:
            raise click.BadParameter(f"{text!r}: a {what} range must go up from 0 or more, like 0-3")
        out += [n for n in range(lo, hi + 1) if n not in out]
    return tuple(out)


def _folds(ctx, param, text: str) -> tuple[int, ...]:
    """``0-2,3`` -> ``(0, 1, 2, 3)``."""
    return _numbers(text, "fold")


def run_options(f):
    """Options every training run takes (shared by train and ablate)."""
    for opt in reversed([
        data_option,
        model_preset_option,
        augment_option,
        fusion_option,
        click.option("--transfer", type=click.Choice(TRANSFERS), default=None,
                     help="GCNGrasp: how tasks and classes unseen in training borrow from seen ones: by shared graph "
                          "neighbours, by those and text similarity, or not (default: the preset's)."),
        click.option("--pose-features/--no-pose-features", default=None,
                     help="Join the geometry probe's pose features to the shape embedding (default: the preset's)."),
        click.option("--support-features/--no-support-features", default=None,
                     help="Join the grasp's height on the object and its directions against gravity (clouds z-up) to "
                          "the shape embedding (default: the preset's)."),
        click.option("--local-shape/--no-local-shape", default=None,
                     help="Object points carry their local shape descriptors (the spread of their neighbourhood at "
                          "two scales; gripper-frame presets; default: the preset's)."),
        click.option("--points", type=click.IntRange(2), default=None,
                     help="Object points in each grasp's input (a crop keeps its share; default: the preset's, "
                          "fast 256; a study: " + ", ".join(f"{k} {v}" for k, v in STUDY_POINTS.items()) + ")."),
        click.option("--node-text", type=click.Choice(NODE_TEXTS), default=None,
                     help="What the text model embeds per graph node: its label and WordNet gloss, or the label "
                          f"alone (default {RunConfig.node_text})."),
        click.option("--epochs", type=click.IntRange(0), default=None,
                     help=f"Training epochs, the cap when early stopping (default {RunConfig.epochs}; "
                          f"{STUDY_EPOCHS} in a study)."),
        patience_option,
        click.option("--min-epochs", type=click.IntRange(1), default=None,
                     help=f"Early stopping never stops before this many epochs (default {RunConfig.min_epochs})."),
        click.option("--val-weights", type=click.Choice(VAL_WEIGHTS), default=None,
                     help="How early stopping weighs the validation's within-task and same-grasp AUCs: by the objects "
                          f"behind each, or evenly (default {RunConfig.val_weights})."),
        click.option("--precision", type=click.Choice(PRECISIONS), default=None,
                     help="Arithmetic of the training steps: fp32, or bf16 (autocast; weights and scores stay fp32; "
                          "fast where the CPU has AVX512-BF16 or AMX). Default fp32; in a study bf16 where the CPU "
                          "has it natively."),
        click.option("--no-early-stopping", is_flag=True, help="Train every epoch and keep the last (no validation)."),
        click.option("--batch-size", type=click.IntRange(1), default=None, help="Global batch size (default 32)."),
        click.option("--train-samples", type=click.IntRange(1), default=None,
                     help="Annotated grasps drawn per epoch, each with all its labelled tasks "
                          f"(default {RunConfig.train_samples or 'all'})."),
        click.option("--all-samples", is_flag=True, help="Use every training sample each epoch."),
        click.option("--lr", type=click.FloatRange(0, min_open=True), default=None, help="Learning rate (default: the preset's)."),
        click.option("--optimizer", type=click.Choice(["adam", "sgd"]), default="adam", show_default=True),
        click.option("--ema", type=click.FloatRange(0, 1, min_open=True, max_open=True), default=None, metavar="DECAY",
                     help=f"Validate, keep and test a moving average of the weights with this decay per step "
                          f"(default {RunConfig.ema})."),
        click.option("--no-ema", is_flag=True, help="Keep the weights as trained (no moving average; as the paper)."),
        seed_option,
        click.option("--split-seed", type=click.IntRange(0), default=0, show_default=True,
                     help="Which categories go to which fold: 0 = the dataset's written splits (as the release), "
                          "another seed draws the folds anew."),
        click.option("--heldout-edges", type=click.Choice(["all", "train"]), default="all", show_default=True,
                     help="Used-For edges of held-out classes/tasks in the graph: all (as the release) or train only."),
        click.option("--no-stage1-negatives", is_flag=True, help="Do not add Stage-1-negative grasps to training."),
        min_score_option("Threshold for generated edges."),
        click.option("--kg", "kg_spec", default=None, metavar="SPEC", help="Knowledge graph (default: global --kg)."),
        quiet_option,
    ]):
        f = opt(f)
    return f


def _run_config(ctx, base: RunConfig | None = None, **o):
    """The RunConfig the shared options describe; options left out keep ``base``'s values."""
    base = base or RunConfig()
    samples = None if o["all_samples"] else (o["train_samples"] or base.train_samples)
    return RunConfig(
        preset=o["preset"], seed=o["seed"], split_seed=o["split_seed"], epochs=o["epochs"] if o["epochs"] is not None else base.epochs,
        batch_size=o["batch_size"] or base.batch_size, train_samples=samples, lr=o["lr"], optimizer=o["optimizer"],
        heldout_edges=o["heldout_edges"], stage1_negatives=not o["no_stage1_negatives"], min_score=o["min_score"],
        kg=o["kg_spec"] or kg_spec(ctx), data=o["data_dir"], augment=o["augment"], fusion=o["fusion"], transfer=o["transfer"],
        pose_features=o["pose_features"], support_features=o["support_features"],
        local_shape=o["local_shape"], points=o["points"] or base.points, ema=None if o["no_ema"] else (o["ema"] or base.ema),
        patience=None if o["no_early_stopping"] else (o["patience"] or base.patience),
        min_epochs=o["min_epochs"] or base.min_epochs, val_weights=o["val_weights"] or base.val_weights,
        node_text=o["node_text"] or base.node_text, precision=o["precision"] or base.precision,
    )


@click.command()
@click.option("--model", type=click.Choice(tuple(MODELS)), default=RunConfig.model, show_default=True)
@variant_option(default=RunConfig.variant)
@click.option("--split", type=click.Choice(SPLITS), default=RunConfig.split, show_default=True)
@click.option("--fold", type=click.IntRange(0, 3), default=0, show_default=True)
@run_options
@click.option("--members", type=click.IntRange(1), default=RunConfig.members, show_default=True,
              help="Train a deep ensemble of this many models (seeds --seed, --seed + 1, ...; member k in "
                   "OUT/members/k) and score with the mean of their logits.")
@click.option("-o", "--out", type=click.Path(file_okay=False), required=True, help="Run folder.")
@click.pass_context
@handle_errors
def train(ctx, model, variant, split, fold, members, out, **o):
    """Train one model on one fold and evaluate it (resumes a killed run)."""
    from dataclasses import replace

    from grasp.experiments.train import run

    cfg = replace(_run_config(ctx, **o), model=model, variant=variant, split=split, fold=fold, members=members)
    doc = run(cfg, out, progress=not o["quiet"])
    if doc:
        _print_run(doc)


def _print_run(doc: dict) -> None:
    from grasp.experiments.discrimination import format_line

    m = doc["metrics"]
    click.echo(f"{doc['run']}: mAP instance {m['instance']['mAP']:.2f}, class {m['class']['mAP']:.2f}, "
               f"task {m['task']['mAP']:.2f} ({doc['test']['samples']} test samples; graph {doc['graph']['variant']} "
               f"{doc['graph']['nodes']} nodes / {doc['graph']['edges']} edges)")
    if "discrimination" in doc:
        click.echo(f"  AUC (95% CI over objects): {format_line(doc['discrimination'])}")
    tr = doc.get("train", {})
    for m in tr.get("members", []):
        click.echo(f"  member seed {m['seed']}: AUC within-task {m['within_task']:.3f}, same-grasp {m['same_grasp']:.3f}; "
                   f"kept epoch {m['best_epoch']} of {m['epochs']}")
    if tr.get("curve"):
        click.echo(f"  early stopping: kept epoch {tr['best_epoch']} of {tr['epochs']} run "
                   f"(validation: " + ", ".join(f"{p['epoch']}: {p['score']:.3f}" for p in tr["curve"]) + ")")


@click.command("eval")
@click.argument("run_dir", type=click.Path(file_okay=False, exists=True))
@json_option
@handle_errors
def evaluate(run_dir, as_json):
    """Metrics of a run (evaluating it first if it has a checkpoint but no metrics yet)."""
    from grasp.experiments.train import run

    doc = run(RunConfig.read(run_dir), run_dir, progress=False)
    if "discrimination" not in doc:  # a run recorded before the discrimination metrics
        from grasp.experiments.discrimination import from_run

        doc = dict(doc, discrimination=from_run(run_dir))
    if as_json:
        return emit_json(doc)
    _print_run(doc)


@click.command()
@click.option("--models", default=",".join(default_study()), show_default=True,
              callback=_names, help="Comma-separated models, of: " + ", ".join(MODELS) + ".")
@click.option("--variants", default=",".join(STUDY_VARIANTS), show_default=True, callback=_names,
              help="Graph variants for GCNGrasp (the first is used by every model).")
@click.option("--splits", default=",".join(STUDY_SPLITS), show_default=True, callback=_names,
              help="Held-out settings, of: " + ", ".join(SPLITS) + ".")
@click.option("--ablation-splits", default=",".join(STUDY_ABLATION_SPLITS), show_default=True,
              callback=_names, help="Held-out settings on which GCNGrasp runs every graph variant (Table 3).")
@click.option("--folds", default="0-3", show_default=True, callback=_folds)
@click.option("--seeds", default=None, callback=lambda ctx, param, v: None if v is None else _numbers(v, "seed"),
              help="Seeds of every learned model, e.g. 0-2: each runs all folds once per seed and the tables "
                   "average over them (default: --seed alone; Random always averages 5).")
@click.option("--members", type=click.IntRange(1), default=STUDY_MEMBERS, show_default=True,
              help="GCNGrasp on the first graph variant of the --ensemble-splits runs as a deep ensemble of this "
                   "many models (its member 0, the single model, keeps a row of its own; 1: no ensembles).")
@click.option("--ensemble-splits", default=",".join(STUDY_ENSEMBLE_SPLITS), show_default=True, callback=_names,
              help="Held-out settings on which GCNGrasp runs as an ensemble (see --members).")
@run_options
@click.option("-o", "--out", type=click.Path(file_okay=False), default="results", show_default=True)
@click.option("--jobs", type=click.IntRange(1), default=None,
              help="Runs at once, each in its own process (default: up to 2, one per core). Results do not depend on it.")
@click.pass_context
@handle_errors
def ablate(ctx, models, variants, splits, ablation_splits, folds, seeds, members, ensemble_splits, out, jobs, **o):
    """Run a study (models x graph variants x held-out settings x folds) and print the tables."""
    from grasp.experiments.report import write_report
    from grasp.experiments.study import StudyConfig, run_study, study_precision

    study = StudyConfig(models=models, variants=variants, splits=splits, ablation_splits=ablation_splits,
                        folds=folds, seeds=seeds or (), members=members, ensemble_splits=ensemble_splits,
                        run=_run_config(ctx, RunConfig(epochs=STUDY_EPOCHS, precision=study_precision(),
                                                       points=STUDY_POINTS.get(o["preset"])), **o))
    import os

    run_study(study, out, progress=not o["quiet"], jobs=jobs or min(2, os.cpu_count() or 1))
    rep = write_report(out)
    click.echo(rep["markdown"])
    click.echo(f"tables and charts in {out}/: results.md, table2.csv, table3.csv, tables.json, "
               + ", ".join(c.split("/")[-1] for c in rep["charts"]))


@click.command()
@click.argument("study_dir", type=click.Path(file_okay=False, exists=True))
@click.option("-o", "--out", type=click.Path(dir_okay=False), default=None, help="Markdown file (default STUDY/results.md).")
@handle_errors
def report(study_dir, out):
    """The paper's Table 2 and Table 3 layouts (Markdown, CSV, JSON) and AP charts from a study."""
    from grasp.experiments.report import write_report

    click.echo(write_report(study_dir, out)["markdown"])
