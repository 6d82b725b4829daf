"""``tog data make | stats | show | split``: the embedded procedural TaskGrasp and real TaskGrasp folders."""
from __future__ import annotations

import click

from cli.common import emit_json, handle_errors
from cli.options import data_dir_argument, data_option, data_preset_option, json_option, quiet_option, seed_option


def _png(ctx, param, value: str | None) -> str | None:
    if value is not None and not value.lower().endswith(".png"):
        raise click.BadParameter(f"{value}: pictures are written as PNG; use a .png file name")
    return value


@click.group()
def data() -> None:
    """Build, inspect and split TaskGrasp datasets (real or procedural)."""


@data.command()
@data_preset_option
@seed_option
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Output folder (default: the user cache, where commands look for the default dataset).")
@click.option("--workers", type=click.IntRange(1), default=None, help="Processes (default: up to 2).")
@quiet_option
@handle_errors
def make(preset, seed, out, workers, quiet):
    """Generate the procedural TaskGrasp (resumes an interrupted build)."""
    from grasp.data.procedural import make as build

    path = build(out, preset=preset, seed=seed, workers=workers, progress=not quiet)
    click.echo(f"dataset ready: {path}")


@data.command()
@data_dir_argument
@click.option("--hist", "hist_png", type=click.Path(dir_okay=False), default=None, callback=_png,
              help="Write the histogram of per-object agreement between tasks (PNG).")
@json_option
@handle_errors
def stats(data_dir, hist_png, as_json):
    """Objects, classes, tasks, grasps, label balance, annotator and task agreement."""
    from grasp.data import procedural
    from grasp.data import stats as st

    s = st.compute(procedural.ensure(data_dir))
    if hist_png:
        st.histogram(s, hist_png)
    if as_json:
        return emit_json(s)
    ta = s["task_agreement"]
    k2 = f"{s['kappa_stage2']:.2f}" if s["kappa_stage2"] is not None else "n/a (no annotator votes)"
    click.echo(f"{s['root']}")
    click.echo(f"objects {s['objects']}, classes {s['classes']}, tasks with labels {s['tasks_with_labels']}, "
               f"annotated grasps {s['grasps']}")
    click.echo(f"stage 1: {s['stage1_pairs']} pairs {s['stage1_labels']}; valid tasks per object "
               f"{s['valid_tasks_per_object']:.1f}; Randolph kappa {s['kappa_stage1']:.2f}")
    click.echo(f"stage 2: {s['stage2_labels']} (positive share {s['stage2_positive_share']:.2f}); Randolph kappa {k2}")
    if ta["min"] is not None:
        click.echo(f"agreement between tasks per object: {ta['min']:.2f} .. {ta['max']:.2f} (median "
                   f"{ta['median']:.2f}); {ta['share_below_0.5']:.0%} of objects below 0.5")


@data.command()
@click.argument("obj", metavar="OBJECT")
@click.option("--task", required=True)
@data_option
@click.option("-o", "--out", type=click.Path(dir_okay=False), required=True)
@handle_errors
def show(obj, task, data_dir, out):
    """Picture of OBJECT's cloud with its grasps coloured by label for TASK (green suitable)."""
    import numpy as np

    from grasp.data import procedural
    from grasp.render import render_grasps

    d = procedural.ensure(data_dir)
    t, labels = d.grasp_labels(obj, task)
    scores = np.array([1.0 if lab == 1 else 0.0 for lab in labels])
    backend = render_grasps(d.cloud(obj), d.grasps(obj), out, scores=scores)
    click.echo(f"wrote {out} ({int(scores.sum())}/{len(scores)} suitable for {t}; {backend})")


@data.command()
@data_dir_argument
@click.option("--kind", type=click.Choice(["instance", "class", "task"]), multiple=True,
              help="Held-out setting (repeatable; default all three).")
@click.option("--folds", type=click.IntRange(2), default=4, show_default=True)
@seed_option
@json_option
@handle_errors
def split(data_dir, kind, folds, seed, as_json):
    """Write held-out splits in the released splits_final format and summarise them."""
    from grasp.data import procedural, splits

    d = procedural.ensure(data_dir)
    summary = {}
    for k in kind or ("instance", "class", "task"):
        splits.write_splits(d, k, folds, seed)
        summary[k] = [{name: len(v) for name, v in f.items()} for f in splits.read_splits(d, k)]
    if as_json:
        return emit_json(summary)
    for k, per_fold in summary.items():
        click.echo(f"{k}: " + "; ".join(f"fold {i}: " + ", ".join(f"{n} {c}" for n, c in f.items())
                                        for i, f in enumerate(per_fold)))
