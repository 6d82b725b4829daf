"""Pictures of the real objects: their part labels (one sheet per object, for ``docs/``) and
grasps coloured by the part they hold.

    python -m grasp.realobjects.pictures docs/real_objects     # one PNG per development object
    python -m grasp.realobjects.pictures --kept 025_mug 2 docs/real_objects/kept_025_mug.png

Label sheets use the project's object renderer (:func:`grasp.objects.views.render`, ray cast,
part colours by role); grasp pictures use matplotlib (gripper wireframes as in
:mod:`grasp.render`).
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

__all__ = ["label_sheet", "write_label_sheets", "grasps_by_part", "kept_candidates_picture"]

VIEWS = ((-55.0, 30.0), (35.0, 30.0), (125.0, 60.0), (-90.0, 89.0))  # (azimuth, elevation) degrees


def label_sheet(obj, path, size: int = 300) -> str:
    """A PNG of ``obj`` (a :class:`~grasp.realobjects.ycb.RealObject`) from four sides (the last
    from above), parts coloured by role, with a legend giving each part's share of the surface."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from grasp.objects.mesh import part_areas
    from grasp.objects.views import render

    area = part_areas(obj.mesh, obj.triangle_labels, len(obj.parts))
    fig = Figure(figsize=(4 * size / 100, size / 100 + 0.5), dpi=100)
    axes = fig.subplots(1, len(VIEWS))
    for ax, (az, el) in zip(axes, VIEWS):
        ax.imshow(render(obj, size=size, azimuth=az, elevation=el))
        ax.set_title(f"azimuth {az:.0f}, elevation {el:.0f}", fontsize=8)
        ax.axis("off")
    handles = [Patch(color=np.asarray(c) / 255, label=f"{p.name} ({p.role}, {a / area.sum():.0%} of the surface)")
               for p, c, a in zip(obj.parts, obj.colours, area)]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=9, frameon=False)
    fig.suptitle(obj.name, fontsize=11)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    fig.savefig(path, format="png")
    return str(path)


def write_label_sheets(folder, names=None) -> list[str]:
    """One :func:`label_sheet` per labelled object (default: the development set) into ``folder``."""
    from grasp.realobjects import DEVELOPMENT_SET
    from grasp.realobjects.ycb import load

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    return [label_sheet(load(n), out / f"{n}.png") for n in (names or DEVELOPMENT_SET)]


def grasps_by_part(cloud, labels, poses, held, part_names, path, title: str = "", size=(900, 700), colours=None) -> str:
    """Matplotlib picture of a capture ``cloud`` ``(N, 3)`` (object points coloured by ``labels``
    ``(N,)``, -1 for the table, not drawn) and grasps ``poses`` ``(K, 4, 4)`` coloured by the part
    index they hold ``held`` ``(K,)`` (-1: none, black); ``colours``: ``(r, g, b)`` 0..255 per part."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    from grasp.render import gripper_segments

    palette = np.array([[0.16, 0.43, 0.86], [0.88, 0.27, 0.16], [0.16, 0.67, 0.31], [0.55, 0.3, 0.7], [0.9, 0.6, 0.1]])
    if colours is not None:
        palette = np.asarray(colours, float) / 255.0
    cloud = np.asarray(cloud, float)[:, :3]
    labels = np.asarray(labels)
    fig = Figure(figsize=(size[0] / 100, size[1] / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    obj = labels >= 0
    pc = np.where(obj[:, None], 0.55 + 0.45 * palette[np.maximum(labels, 0) % len(palette)], 0.8)
    ax.scatter(*cloud[obj].T, s=2.0, c=pc[obj], depthshade=False)
    seg = gripper_segments(poses)
    col = np.where(np.asarray(held)[:, None] >= 0, palette[np.maximum(held, 0) % len(palette)], 0.0)
    ax.add_collection3d(Line3DCollection(seg.reshape(-1, 2, 3), colors=np.repeat(col, seg.shape[1], axis=0), linewidths=1.0))
    pts = np.concatenate([cloud[obj], seg.reshape(-1, 3)])
    lo, hi = pts.min(0), pts.max(0)
    c, r = (lo + hi) / 2, np.max(hi - lo) / 2
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=35, azim=-60)
    ax.set_axis_off()
    legend = [Line2D([0], [0], color=palette[i % len(palette)], lw=2, label=f"on {n}") for i, n in enumerate(part_names)]
    legend.append(Line2D([0], [0], color="k", lw=2, label="on no single part"))
    ax.legend(handles=legend, loc="upper left", fontsize=9)
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, format="png")
    return str(path)


def kept_candidates_picture(name: str, pose: int, path, n_views: int = 1) -> str:
    """The kept candidates of ``tog infer``'s pipeline (:func:`grasp.candidates.tabletop_candidates`)
    on one capture of object ``name`` (capture seed ``pose``), coloured by the part they hold."""
    from grasp.candidates import tabletop_candidates
    from grasp.realobjects.capture import tabletop_capture
    from grasp.realobjects.checks import SceneChecker
    from grasp.realobjects.ycb import load

    obj = load(name)
    cap = tabletop_capture(obj, seed=pose, n_views=n_views)
    c = tabletop_candidates(cap.cloud, viewpoint=cap.cameras, seed=pose)
    res = SceneChecker(obj).check(c.poses, cap.object_pose)
    held = np.where(res.good, res.held_part, -1)
    near = np.linalg.norm(cap.cloud[:, :2] - cap.object_cloud[:, :2].mean(0), axis=1) < 0.12
    title = (f"{name}, capture {pose}: {len(c.poses)} kept of {len(c.sampled.poses)} candidates, "
             f"{res.good.mean():.0%} of the kept good (checked on the mesh and the table)\nblack: not good, or on no single part")
    return grasps_by_part(cap.cloud[near], cap.labels[near], c.poses, held, obj.part_names, path, title=title,
                          colours=obj.colours)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--kept":  # --kept OBJECT POSE PNG
        print(kept_candidates_picture(sys.argv[2], int(sys.argv[3]), sys.argv[4]))
    else:
        for p in write_label_sheets(sys.argv[1] if len(sys.argv) > 1 else "docs/real_objects"):
            print(p)
