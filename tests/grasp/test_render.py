import numpy as np
import pytest

from grasp.errors import RenderError
from grasp.render import render_grasps, score_colors

PNG = b"\x89PNG\r\n\x1a\n"


def test_score_colours_green_high_red_low():
    c = score_colors(np.array([0.0, 1.0]), 2)
    assert c[0, 0] > c[0, 1] and c[1, 1] > c[1, 0]
    # scores outside [0, 1] are min-max scaled
    assert np.allclose(score_colors(np.array([-3.0, 5.0]), 2), c)
    with pytest.raises(RenderError, match="3 scores for 2"):
        score_colors(np.zeros(3), 2)


def test_matplotlib_png(tmp_path, mug, mug_grasps):
    out = tmp_path / "m.png"
    used = render_grasps(mug[3], mug_grasps.poses[:10], out, scores=mug_grasps.quality[:10], backend="matplotlib", size=(320, 240))
    assert used == "matplotlib" and out.read_bytes()[:8] == PNG and out.stat().st_size > 5000


def test_open3d_png_or_fallback(tmp_path, mug, mug_grasps):
    out = tmp_path / "o.png"
    used = render_grasps(mug[3], mug_grasps.poses[:10], out, backend="auto", size=(320, 240))
    assert used in ("open3d", "matplotlib") and out.read_bytes()[:8] == PNG


def test_bad_render_requests(tmp_path, mug, mug_grasps):
    with pytest.raises(RenderError, match="PNG"):
        render_grasps(mug[3], mug_grasps.poses[:2], tmp_path / "x.jpg", backend="matplotlib")
    with pytest.raises(RenderError, match="no such folder"):
        render_grasps(mug[3], mug_grasps.poses[:2], tmp_path / "nope" / "x.png", backend="matplotlib")
    with pytest.raises(RenderError, match="unknown render backend"):
        render_grasps(mug[3], mug_grasps.poses[:2], tmp_path / "x.png", backend="vtk")
