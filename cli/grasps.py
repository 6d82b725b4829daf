"""``tog grasps``: sample antipodal grasps on a cloud and draw them.

    tog grasps sample CLOUD [-n 600] [--select 50] [--seed 0] -o grasps.npy [--render grasps.png]
    tog grasps render CLOUD grasps.npy [--scores scores.npy] -o view.png

Grasps are saved as a ``(K, 4, 4)`` float array in the cloud's (input) frame, TaskGrasp gripper
convention (approach +x, closing y); see ``grasp/geometry.py``.
"""
from __future__ import annotations

from pathlib import Path

import click

from cli.common import emit_json, handle_errors
from cli.options import json_option, seed_option


def _bbox(value: str | None):
    if value is None:
        return None
    try:
        box = [float(v) for v in value.split(",")]
    except ValueError:
        raise click.BadParameter("expected six numbers xmin,ymin,zmin,xmax,ymax,zmax") from None
    if len(box) != 6:
        raise click.BadParameter("expected six numbers xmin,ymin,zmin,xmax,ymax,zmax")
    return box


def _load_grasps(path: Path):
    import numpy as np

    from grasp.errors import CloudFileError
    from grasp.geometry import as_poses

    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise CloudFileError(f"{path}: cannot read grasps ({exc})") from None
    try:
        return as_poses(arr)
    except ValueError as exc:
        raise CloudFileError(f"{path}: {exc}") from None


@click.group()
def grasps() -> None:
    """Sample 6-DOF antipodal grasps on point clouds and draw them."""


@grasps.command()
@click.argument("cloud", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-n", "n", type=click.IntRange(min=1), default=600, show_default=True, help="Grasps to sample.")
@click.option("--select", "n_select", type=click.IntRange(min=1), default=None, help="Keep a spread-out subset of this size (farthest point sampling).")
@seed_option
@click.option("-o", "--out", type=click.Path(dir_okay=False, path_type=Path), required=True, help="Output .npy, (K, 4, 4) float.")
@click.option("--quality-out", type=click.Path(dir_okay=False, path_type=Path), default=None, help="Also save the per-grasp quality (K,) .npy.")
@click.option("--render", "render_path", type=click.Path(dir_okay=False, path_type=Path), default=None, help="Also draw the grasps into this PNG.")
@click.option("--voxel", type=click.FloatRange(min=0, min_open=True), default=None, help="Voxel down-sampling size (m) first.")
@click.option("--remove-plane", is_flag=True, help="Remove the support plane (RANSAC) and split the rest into objects (DBSCAN).")
@click.option("--object", "object_index", type=int, default=None, help="With --remove-plane: the object by size rank (0 = largest).")
@click.option("--bbox", default=None, metavar="X0,Y0,Z0,X1,Y1,Z1", help="With --remove-plane: the object inside this box.")
@click.option("--eps", type=click.FloatRange(min=0, min_open=True), default=0.01, show_default=True, help="DBSCAN neighbour distance (m).")
@click.option("--drop-nan", is_flag=True, help="Drop points with NaN/inf coordinates instead of failing.")
@json_option
@handle_errors
def sample(cloud, n, n_select, seed, out, quality_out, render_path, voxel, remove_plane, object_index, bbox, eps, drop_nan, as_json):
    """Sample grasps on CLOUD (.ply, .pcd, .xyz or .npy; metres)."""
    import numpy as np

    from grasp.errors import CloudError
    from grasp.sampler import sample_grasps, select
    from grasp.scene import extract_object, load_cloud, voxel_downsample

    box = _bbox(bbox)
    if (object_index is not None or box is not None) and not remove_plane:
        raise CloudError("--object and --bbox pick among the objects found by --remove-plane; add --remove-plane")
    if out.suffix.lower() != ".npy":
        raise CloudError(f"{out}: grasps are saved as .npy")
    pts = load_cloud(cloud, drop_nonfinite=drop_nan)
    info = None
    if remove_plane:
        pts, info = extract_object(pts, voxel=voxel, eps=eps, index=object_index, bbox=box, seed=seed)
    elif voxel:
        pts = voxel_downsample(pts, voxel)
    result = sample_grasps(pts, n=n, seed=seed)
    poses, quality = result.poses, result.quality
    if n_select is not None:
        keep = select(poses, n_select)
        poses, quality = poses[keep], quality[keep]
    np.save(out, poses)
    if quality_out is not None:
        np.save(quality_out, quality)
    backend = None
    if render_path is not None:
        from grasp.render import render_grasps

        backend = render_grasps(pts, poses, render_path, scores=quality)
    if as_json:
        emit_json(
            {
                "cloud": str(cloud),
                "object_points": int(len(pts)),
                "sampled": int(len(result)),
                "saved": int(len(poses)),
                "out": str(out),
                "seconds": round(result.timings["total"], 3),
                "stages": {k: round(v, 4) for k, v in result.timings.items() if k != "total"},
                "scene": None if info is None else info.__dict__,
                "render": None if render_path is None else {"path": str(render_path), "backend": backend},
            }
        )
    else:
        click.echo(f"{len(poses)} grasps ({len(result)} sampled in {result.timings['total']:.2f} s) -> {out}")
        if render_path is not None:
            click.echo(f"picture ({backend}) -> {render_path}")


@grasps.command()
@click.argument("cloud", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("grasps_file", metavar="GRASPS", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--scores", type=click.Path(dir_okay=False, path_type=Path), default=None, help="(K,) .npy of scores: green high, red low.")
@click.option("-o", "--out", type=click.Path(dir_okay=False, path_type=Path), required=True, help="Output PNG.")
@click.option("--backend", type=click.Choice(["auto", "open3d", "matplotlib"]), default="auto", show_default=True)
@click.option("--size", type=(click.IntRange(16), click.IntRange(16)), default=(800, 600), show_default=True, help="Width and height in pixels.")
@json_option
@handle_errors
def render(cloud, grasps_file, scores, out, backend, size, as_json):
    """Draw CLOUD with the grasps of GRASPS (.npy, (K, 4, 4)) as gripper wireframes."""
    import numpy as np

    from grasp.errors import CloudFileError
    from grasp.render import render_grasps
    from grasp.scene import load_cloud

    pts = load_cloud(cloud, min_points=1)
    poses = _load_grasps(grasps_file)
    score_arr = None
    if scores is not None:
        try:
            score_arr = np.load(scores, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise CloudFileError(f"{scores}: cannot read scores ({exc})") from None
    used = render_grasps(pts, poses, out, scores=score_arr, backend=backend, size=tuple(size))
    if as_json:
        emit_json({"out": str(out), "backend": used, "grasps": int(len(poses))})
    else:
        click.echo(f"{len(poses)} grasps drawn ({used}) -> {out}")
