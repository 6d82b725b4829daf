"""``tog train | eval | ablate | report``: the paper's experiments and graph ablations."""
from __future__ import annotations

import click

from cli.common import emit_json, handle_errors, json_option


def _folds(text: str) -> tuple[int, ...]:
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return tuple(out)


def run_options(f):
    """Options every training run takes (shared by train and ablate)."""
    for opt in reversed([
        click.option("--data", "data_dir", type=click.Path(file_okay=False, exists=True), default=None,
                     help="TaskGrasp folder (default: the embedded procedural dataset, built on first use)."),
        click.option("--preset", type=click.Choice(["cpu", "paper", "tiny"]), default="cpu", show_default=True),
        click.option("--epochs", type=click.IntRange(0), default=None, help="Training epochs (default 2)."),
        click.option("--batch-size", type=click.IntRange(1), default=None, help="Global batch size (default 32)."),
        click.option("--train-samples", type=click.IntRange(1), default=None,
                     help="Annotated grasps drawn per epoch, each with all its labelled tasks (default 800)."),
        click.option("--all-samples", is_flag=True, help="Use every training sample each epoch."),
        click.option("--lr", type=float, default=None, help="Learning rate (default: the preset's)."),
        click.option("--optimizer", type=click.Choice(["adam", "sgd"]), default="adam", show_default=True),
        click.option("--seed", type=int, default=0, show_default=True),
        click.option("--heldout-edges", type=click.Choice(["all", "train"]), default="all", show_default=True,
                     help="Used-For edges of held-out classes/tasks in the graph: all (as the release) or train only."),
        click.option("--no-stage1-negatives", is_flag=True, help="Do not add Stage-1-negative grasps to training."),
        click.option("--min-score", type=click.FloatRange(0, 1), default=0.0, help="Threshold for generated edges."),
        click.option("--kg", "kg_spec", default=None, metavar="SPEC", help="Knowledge graph (default: global --kg)."),
        click.option("--quiet", is_flag=True, help="No progress bars."),
    ]):
        f = opt(f)
    return f


def _run_config(ctx, **o):
    from grasp.experiments.config import RunConfig

    base = RunConfig()
    samples = None if o["all_samples"] else (o["train_samples"] or base.train_samples)
    return RunConfig(
        preset=o["preset"], seed=o["seed"], epochs=o["epochs"] if o["epochs"] is not None else base.epochs,
        batch_size=o["batch_size"] or base.batch_size, train_samples=samples, lr=o["lr"], optimizer=o["optimizer"],
        heldout_edges=o["heldout_edges"], stage1_negatives=not o["no_stage1_negatives"], min_score=o["min_score"],
        kg=o["kg_spec"] or (ctx.find_root().obj or {}).get("kg_spec"), data=o["data_dir"],
    )


@click.command()
@click.option("--model", type=click.Choice(["gcngrasp", "sgn", "sgn-we", "random"]), default="gcngrasp", show_default=True)
@click.option("--variant", default="tasks+wordnet", show_default=True)
@click.option("--split", type=click.Choice(["instance", "class", "task"]), default="task", show_default=True)
@click.option("--fold", type=click.IntRange(0, 3), default=0, show_default=True)
@run_options
@click.option("-o", "--out", type=click.Path(file_okay=False), required=True, help="Run folder.")
@click.pass_context
@handle_errors
def train(ctx, model, variant, split, fold, out, **o):
    """Train one model on one fold and evaluate it (resumes a killed run)."""
    from dataclasses import replace

    from grasp.experiments.train import run

    cfg = replace(_run_config(ctx, **o), model=model, variant=variant, split=split, fold=fold)
    doc = run(cfg, out, progress=not o["quiet"])
    if doc:
        _print_run(doc)


def _print_run(doc: dict) -> None:
    m = doc["metrics"]
    click.echo(f"{doc['run']}: mAP instance {m['instance']['mAP']:.2f}, class {m['class']['mAP']:.2f}, "
               f"task {m['task']['mAP']:.2f} ({doc['test']['samples']} test samples; graph {doc['graph']['variant']} "
               f"{doc['graph']['nodes']} nodes / {doc['graph']['edges']} edges)")


@click.command("eval")
@click.argument("run_dir", type=click.Path(file_okay=False, exists=True))
@json_option
@handle_errors
def evaluate(run_dir, as_json):
    """Metrics of a run (evaluating it first if it has a checkpoint but no metrics yet)."""
    import json
    from pathlib import Path

    from grasp.experiments.config import RunConfig
    from grasp.experiments.train import run
    from kg.errors import TogError

    p = Path(run_dir)
    if not (p / "config.json").is_file():
        raise TogError(f"{p}: not a run folder (no config.json)")
    doc = run(RunConfig.from_json(json.loads((p / "config.json").read_text())), p, progress=False)
    if as_json:
        return emit_json(doc)
    _print_run(doc)


@click.command()
@click.option("--models", default="gcngrasp,sgn,sgn-we,random", show_default=True)
@click.option("--variants", default="tasks+wordnet,tasks,wordnet", show_default=True,
              help="Graph variants for GCNGrasp (the first is used by every model).")
@click.option("--splits", default="task", show_default=True)
@click.option("--folds", default="0-3", show_default=True)
@run_options
@click.option("-o", "--out", type=click.Path(file_okay=False), default="results", show_default=True)
@click.pass_context
@handle_errors
def ablate(ctx, models, variants, splits, folds, out, **o):
    """Run a study (models x graph variants x held-out settings x folds) and print the tables."""
    from grasp.experiments.report import write_report
    from grasp.experiments.study import StudyConfig, run_study

    study = StudyConfig(models=tuple(m.strip() for m in models.split(",")),
                        variants=tuple(v.strip() for v in variants.split(",")),
                        splits=tuple(s.strip() for s in splits.split(",")), folds=_folds(folds),
                        run=_run_config(ctx, **o))
    run_study(study, out, progress=not o["quiet"])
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
