"""Pictures of a cloud with grasps drawn as gripper wireframes, coloured by score.

Green is a high score, red a low one (scores in [0, 1] are used as they are, others are
min-max scaled). Two backends write the same kind of PNG:

- ``open3d``: ``OffscreenRenderer`` (CPU software Vulkan, about 1.5 s). It runs in a child
  process, so a missing graphics stack cannot crash the caller, and its log stays quiet;
- ``matplotlib``: the Agg backend, always available.

``backend="auto"`` tries open3d and falls back to matplotlib.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from grasp.errors import RenderError
from grasp.geometry import DEFAULT_HAND, HandGeometry, as_poses, control_points

__all__ = ["render_grasps", "score_colors", "gripper_segments", "BACKENDS"]

BACKENDS = ("auto", "open3d", "matplotlib")


HIGHLIGHT = (0.1, 0.35, 1.0)  # the chosen grasp


def score_colors(scores: np.ndarray | None, k: int) -> np.ndarray:
    """``(k, 3) float`` RGB in [0, 1] from red (low) through yellow to green (high)."""
    if scores is None:
        return np.tile([0.1, 0.7, 0.2], (k, 1))
    s = np.asarray(scores, float).reshape(-1)
    if len(s) != k:
        raise RenderError(f"{len(s)} scores for {k} grasps")
    if not np.all(np.isfinite(s)):
        raise RenderError("scores contain NaN or infinite values")
    if s.min() < 0 or s.max() > 1:
        span = s.max() - s.min()
        s = (s - s.min()) / span if span > 0 else np.full_like(s, 0.5)
    red = np.clip(2.0 * (1.0 - s), 0.0, 1.0)
    green = np.clip(2.0 * s, 0.0, 1.0)
    return np.stack([red * 0.9, green * 0.8, np.full_like(s, 0.1)], axis=1)


def gripper_segments(poses: np.ndarray, hand: HandGeometry = DEFAULT_HAND) -> np.ndarray:
    """``(K, 6, 2, 3) float``: the wireframe segments of each gripper in object coordinates."""
    cp = control_points(poses, hand)  # (K, 7, 3)
    seg = hand.wireframe()
    return np.stack([cp[:, seg[:, 0]], cp[:, seg[:, 1]]], axis=2)


def _cloud_colors(cloud: np.ndarray) -> np.ndarray:
    if cloud.shape[1] == 6:
        return np.clip(cloud[:, 3:6] / 255.0, 0, 1)
    z = cloud[:, 2]
    t = (z - z.min()) / max(np.ptp(z), 1e-9)
    return np.stack([0.35 + 0.3 * t, 0.4 + 0.3 * t, 0.55 + 0.3 * t], axis=1)


def _view(cloud: np.ndarray, segments: np.ndarray):
    """Camera target, eye and up for a three-quarter view of everything drawn."""
    pts = np.concatenate([cloud[:, :3], segments.reshape(-1, 3)]) if len(segments) else cloud[:, :3]
    lo, hi = pts.min(0), pts.max(0)
    center = (lo + hi) / 2
    radius = max(np.linalg.norm(hi - lo) / 2, 1e-3)
    eye = center + radius * 2.2 * np.array([0.9, -1.1, 0.8]) / np.linalg.norm([0.9, -1.1, 0.8])
    return center, eye, np.array([0.0, 0.0, 1.0])


def render_grasps(
    cloud: np.ndarray,
    poses: np.ndarray,
    out: str | Path,
    scores: np.ndarray | None = None,
    hand: HandGeometry = DEFAULT_HAND,
    backend: str = "auto",
    size: tuple[int, int] = (800, 600),
    highlight: int | None = None,
) -> str:
    """Draw ``cloud`` ``(N, 3)``/``(N, 6)`` and grasps ``poses`` ``(K, 4, 4)`` (optional ``scores``
    ``(K,)``) into the PNG ``out``; grasp ``highlight`` (an index) is drawn thick and blue, like
    the executed grasp of the paper's robot figure. Returns the backend that produced it."""
    from grasp.scene import validate_cloud

    if backend not in BACKENDS:
        raise RenderError(f"unknown render backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    cloud = validate_cloud(cloud, min_points=1)
    poses = as_poses(poses) if len(np.asarray(poses)) else np.zeros((0, 4, 4))
    colors = score_colors(scores, len(poses))
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise RenderError(f"{out}: pictures are written as PNG; use a .png file name")
    if not out.parent.exists():
        raise RenderError(f"{out.parent}: no such folder")
    segments = gripper_segments(poses, hand) if len(poses) else np.zeros((0, 6, 2, 3))
    if highlight is not None:
        if not 0 <= highlight < len(poses):
            raise RenderError(f"highlight index {highlight} outside the {len(poses)} grasps")
        colors = colors.copy()
        colors[highlight] = HIGHLIGHT
        # draw it last (on top) and thick: the renderers take the last grasp as the highlighted one
        order = [i for i in range(len(poses)) if i != highlight] + [highlight]
        segments, colors = segments[order], colors[order]
    thick_last = highlight is not None
    if backend in ("auto", "open3d"):
        err = _render_open3d_isolated(cloud, segments, colors, out, size, thick_last)
        if err is None:
            return "open3d"
        if backend == "open3d":
            raise RenderError(f"open3d offscreen rendering failed: {err}")
    _render_matplotlib(cloud, segments, colors, out, size, thick_last)
    return "matplotlib"


# -- matplotlib ---------------------------------------------------------------------------------
def _render_matplotlib(cloud, segments, colors, out: Path, size, thick_last: bool = False) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    pts = cloud[:, :3]
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1.5, c=_cloud_colors(cloud), depthshade=False)
    if len(segments):
        widths = np.full(len(segments), 1.6)
        if thick_last:
            widths[-1] = 4.5
        lines = Line3DCollection(segments.reshape(-1, 2, 3), colors=np.repeat(colors, segments.shape[1], axis=0),
                                 linewidths=np.repeat(widths, segments.shape[1]))
        ax.add_collection3d(lines)
    allp = np.concatenate([pts, segments.reshape(-1, 3)]) if len(segments) else pts
    lo, hi = allp.min(0), allp.max(0)
    c, r = (lo + hi) / 2, max(np.max(hi - lo) / 2, 1e-3)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=25, azim=-50)
    ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(out, format="png")


# -- open3d (child process) ---------------------------------------------------------------------
def _render_open3d_isolated(cloud, segments, colors, out: Path, size, thick_last: bool = False,
                            timeout: float = 120.0) -> str | None:
    """Render with open3d in a child process; returns None on success, else the reason."""
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "scene.npz"
        np.savez(data, cloud=cloud, segments=segments, colors=colors, size=np.asarray(size),
                 thick_last=np.asarray(thick_last))
        cmd = [sys.executable, "-m", "grasp.render", str(data), str(out)]
        env = dict(os.environ)
        root = str(Path(__file__).resolve().parent.parent)
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
        except subprocess.TimeoutExpired:
            return f"timed out after {timeout:.0f} s"
        if proc.returncode != 0 or not out.is_file():
            tail = (proc.stderr or proc.stdout).strip().splitlines()
            return tail[-1] if tail else f"exit status {proc.returncode}"
    return None


def _render_open3d(data_path: str, out: str) -> None:
    import open3d as o3d
    from open3d.visualization import rendering

    data = np.load(data_path)
    cloud, segments, colors = data["cloud"], data["segments"], data["colors"]
    w, h = (int(v) for v in data["size"])
    renderer = rendering.OffscreenRenderer(w, h)
    renderer.scene.set_background([1.0, 1.0, 1.0, 1.0])
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(cloud[:, :3]))
    pcd.colors = o3d.utility.Vector3dVector(_cloud_colors(cloud))
    mat = rendering.MaterialRecord()
    mat.shader, mat.point_size = "defaultUnlit", 3.0
    renderer.scene.add_geometry("cloud", pcd, mat)
    thick = bool(data["thick_last"]) if "thick_last" in data else False
    groups = [("grasps", segments[:-1] if thick else segments, colors[:-1] if thick else colors, 2.0)]
    if thick and len(segments):
        groups.append(("best", segments[-1:], colors[-1:], 6.0))
    for name, segs, cols, width in groups:
        if not len(segs):
            continue
        flat = segs.reshape(-1, 3)
        lines = o3d.geometry.LineSet(
            o3d.utility.Vector3dVector(flat), o3d.utility.Vector2iVector(np.arange(len(flat)).reshape(-1, 2))
        )
        lines.colors = o3d.utility.Vector3dVector(np.repeat(cols, segs.shape[1], axis=0))
        lmat = rendering.MaterialRecord()
        lmat.shader, lmat.line_width = "unlitLine", width
        renderer.scene.add_geometry(name, lines, lmat)
    center, eye, up = _view(cloud, segments)
    renderer.setup_camera(45.0, center, eye, up)
    img = renderer.render_to_image()
    if not o3d.io.write_image(out, img):
        raise RuntimeError(f"cannot write {out}")


if __name__ == "__main__":  # child process of _render_open3d_isolated
    _render_open3d(sys.argv[1], sys.argv[2])
