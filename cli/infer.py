"""``tog infer``: task-oriented grasps on a user's own capture."""
from __future__ import annotations

import click

from cli.common import emit_json, handle_errors
from cli.options import json_option, kg_spec, quiet_option, seed_option


@click.command()
@click.argument("cloud", type=click.Path(dir_okay=False, exists=True))
@click.option("--task", required=True, help="A task of the knowledge graph (pour, handover, ...).")
@click.option("--object", "obj", required=True, help="Object class: a synset (mug.n.04) or an unambiguous lemma (mug).")
@click.option("--checkpoint", "run_dir", type=click.Path(file_okay=False, exists=True), default=None,
              help="Run folder of `tog train` (default: the default GCNGrasp, trained on first use).")
@click.option("--object-index", type=click.IntRange(0), default=None, help="Which object (largest first) after table removal.")
@click.option("--bbox", nargs=6, type=float, default=None, metavar="XMIN YMIN ZMIN XMAX YMAX ZMAX",
              help="Pick the object inside this box (metres, input frame).")
@click.option("--voxel", type=float, default=None, help="Voxel down-sampling size in metres.")
@click.option("--no-table", is_flag=True, help="The cloud holds only the object: skip table removal.")
@click.option("--camera", nargs=3, type=float, default=None, metavar="X Y Z",
              help="Centre of the camera that took the cloud (its frame and units: metres, times --scale): the "
                   "hidden side is completed by symmetry and hands stay in the space the camera saw.")
@click.option("--scale", type=float, default=1.0, show_default=True, help="Multiply coordinates (0.001 for millimetres).")
@click.option("-n", "--candidates", type=click.IntRange(1), default=600, show_default=True)
@click.option("--keep", type=click.IntRange(1), default=50, show_default=True, help="Candidates scored (kept for coverage of the object's regions).")
@seed_option
@click.option("--no-render", is_flag=True, help="Skip view.png.")
@click.option("-o", "--out", type=click.Path(file_okay=False), required=True)
@quiet_option
@json_option
@click.pass_context
@handle_errors
def infer(ctx, cloud, task, obj, run_dir, object_index, bbox, voxel, no_table, camera, scale, candidates, keep, seed,
          no_render, out, quiet, as_json):
    """Segment the table, sample stable grasps, score them for TASK, write the ranked grasps."""
    import math

    if camera is not None:
        if not all(math.isfinite(v) for v in camera):
            raise click.ClickException(f"--camera must be three finite numbers, got {' '.join(map(str, camera))}")
        if no_table:
            raise click.ClickException("--camera needs the table (the hidden side is completed about vertical planes "
                                       "over it); drop --no-table or --camera")
    from grasp.infer import infer as run_infer
    from grasp.infer import write_outputs

    spec = kg_spec(ctx)
    res = run_infer(cloud, task, obj, run_dir=run_dir, kg_spec=spec, object_index=object_index,
                    bbox=list(bbox) if bbox else None, voxel=voxel, remove_table=not no_table, scale=scale,
                    viewpoint=None if camera is None else [v * scale for v in camera],
                    n_candidates=candidates, n_scored=keep, seed=seed, progress=not quiet)
    files = write_outputs(res, out, render=not no_render)
    for w in res.warnings:
        click.echo(f"warning: {w}", err=True)
    if as_json:
        return emit_json({"task": res.task, "object_class": res.object_class, "best_score": float(res.scores[0]),
                          "best_pose": res.poses[0].tolist(), "timings_s": res.timings, "files": files})
    t = res.timings
    click.echo(f"{res.object_class} for {res.task}: best of {len(res.scores)} candidates scores {res.scores[0]:.3f} "
               f"(median {float(sorted(res.scores)[len(res.scores) // 2]):.3f})")
    click.echo("time: " + ", ".join(f"{k} {v:.2f} s" for k, v in t.items()))
    click.echo("wrote " + ", ".join(v for k, v in files.items() if k != "renderer"))
