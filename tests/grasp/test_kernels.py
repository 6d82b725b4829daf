"""The compiled collision loops (grasp.sampler.kernels) against their numpy reference: the same
hands give the same placements, variants, bands and antipodal results, and whole sampler runs give
the same grasps, bit for bit (with and without a table)."""
import numpy as np
import pytest

from grasp.sampler import kernels
from tests.realobjects.conftest import knife, knife_capture  # noqa: F401  (fixtures: the knife on the table)


class _Clock:
    def lap(self, stage):
        pass


def _recorded_batches(run, limit=6):
    """Run ``run()`` with the numpy code, recording the arguments of its ``evaluate`` calls."""
    import grasp.sampler.driver as driver

    calls, original = [], driver.evaluate

    def spy(hands, placer, cfg, hand, clock, **kw):
        if len(calls) < limit:
            calls.append((hands, placer, cfg, hand, kw))
        return original(hands, placer, cfg, hand, clock, **kw)

    driver.evaluate = spy
    try:
        with kernels.use(False):
            run()
    finally:
        driver.evaluate = original
    return calls


def _assert_same_evaluation(calls):
    from grasp.sampler.evaluate import evaluate

    assert calls and any(not kw.get("recentre") for *_, kw in calls) and any(kw.get("recentre") for *_, kw in calls)
    for hands, placer, cfg, hand, kw in calls:
        with kernels.use(False):
            ref = evaluate(hands, placer, cfg, hand, _Clock(), **kw)
            ref_yc = placer.best_offsets(hands)
        with kernels.use(True):
            got = evaluate(hands, placer, cfg, hand, _Clock(), **kw)
            got_yc = placer.best_offsets(hands)
        np.testing.assert_array_equal(got_yc, ref_yc)
        assert len(got) == len(ref)
        for a, b in zip(got, ref):
            np.testing.assert_array_equal(a, b)
        assert ref[1].any()  # some variants pass: the comparison covers the antipodal inputs


def test_numba_is_there():
    assert kernels.enabled(), "numba is a dependency of the grasp extra; the compiled loops must run here"


def test_kernels_match_numpy_on_an_object_alone(mug):
    from grasp.sampler import sample_grasps

    calls = _recorded_batches(lambda: sample_grasps(mug[3], n=60, seed=3))
    assert any(h.z_source is not None and h.z_source[2] > 0 for h, *_ in calls)  # heights by modulo
    _assert_same_evaluation(calls)


def test_kernels_match_numpy_on_a_table(knife_capture):
    from grasp.candidates import tabletop_candidates

    cap = knife_capture
    calls = _recorded_batches(lambda: tabletop_candidates(cap.cloud, viewpoint=cap.cameras, seed=0))
    assert all(h.table is not None for h, *_ in calls)
    assert any(h.z_source[1] is not None for h, *_ in calls)  # heights through a map
    _assert_same_evaluation(calls)


def test_lane_and_window_minima_on_random_hands():
    from grasp.geometry import DEFAULT_HAND
    from grasp.sampler.collision import Hands, Placer
    from grasp.sampler.config import SamplerConfig

    rng = np.random.default_rng(0)
    counts = rng.integers(1, 300, size=200)
    T = int(counts.sum())
    starts = np.cumsum(counts) - counts
    hid = np.repeat(np.arange(len(counts)), counts)
    X = rng.uniform(-0.1, 0.1, T).astype(np.float32)
    Y = rng.uniform(-0.2, 0.2, T).astype(np.float32)  # beyond the search range too
    hands = Hands(X, Y, starts, hid, None, None)
    placer = Placer(DEFAULT_HAND, SamplerConfig())
    yc = rng.choice(placer.offsets, size=len(counts))
    with kernels.use(False):
        ref = placer.best_offsets(hands), *placer.place(hands, yc)
    with kernels.use(True):
        got = placer.best_offsets(hands), *placer.place(hands, yc)
    for a, b in zip(got, ref):
        np.testing.assert_array_equal(a, b)
    assert np.isfinite(ref[0]).any()


@pytest.mark.parametrize("recentre", [False, True])
def test_evaluate_matches_numpy_on_random_hands_on_a_grid(recentre):
    """Random hands whose points, hand and margins lie on a binary grid (exact in float32): many
    points sit exactly on a lane's, a band's or a depth's border, where a comparison written the
    other way round would differ."""
    from grasp.geometry import HandGeometry
    from grasp.sampler.collision import Hands, Placer
    from grasp.sampler.config import SamplerConfig
    from grasp.sampler.evaluate import evaluate

    rng = np.random.default_rng(1)
    q = 2.0**-9  # about 2 mm
    hand = HandGeometry(opening=72 * q, finger_width=5 * q, finger_depth=32 * q, hand_height=10 * q)
    cfg = SamplerConfig(min_support=4, margin=q, palm_margin=2 * q, height_margin=q, offset_step=3 * q, bin_size=q,
                        contact_band=2 * q, first_touch=q)
    counts = rng.integers(20, 400, size=300)
    T = int(counts.sum())
    starts = np.cumsum(counts) - counts
    hid = np.repeat(np.arange(len(counts)), counts)
    grid = np.float32(q / 4)
    X = (rng.integers(-70, 400, T) * grid).astype(np.float32)
    half = rng.integers(10, 160, size=len(counts))[hid]  # each hand holds a block up to 8 cm wide
    Y = (rng.integers(-half, half + 1) * grid).astype(np.float32)
    Z = (rng.integers(-24, 25, T) * grid).astype(np.float32)
    N = rng.normal(size=(3, T)).astype(np.float32)
    N /= np.linalg.norm(N, axis=0)
    N[:, rng.random(T) < 0.9] = np.array([[0], [1], [0]], np.float32)  # most along the closing axis
    trusted = rng.random(T) < 0.97

    def gather(el):
        return N[:, el], trusted[el]

    hands = Hands(X, Y, starts, hid, gather, Z.__getitem__, None, (Z, None, 0))
    placer = Placer(hand, cfg)
    kw = dict(recentre=recentre, tips=(4 * q, 8 * q, 16 * q), extents=True)
    with kernels.use(False):
        ref = evaluate(hands, placer, cfg, hand, _Clock(), **kw)
        rel = placer.place(hands, np.nan_to_num(placer.best_offsets(hands)))[1]
        assert (np.abs(rel) == np.float32(placer.inner)).any()  # points right on the closing lane's border
    with kernels.use(True):
        got = evaluate(hands, placer, cfg, hand, _Clock(), **kw)
    for a, b in zip(got, ref):
        np.testing.assert_array_equal(a, b)
    assert ref[1].any() and not ref[1].all()


@pytest.mark.parametrize("table", [False, True])
def test_whole_runs_are_identical(mug, knife_capture, table):
    from grasp.candidates import tabletop_candidates
    from grasp.sampler import sample_grasps

    if table:
        cap = knife_capture

        def run():
            return tabletop_candidates(cap.cloud, viewpoint=cap.cameras, seed=1).sampled
    else:
        def run():
            return sample_grasps(mug[3], n=80, seed=1)
    with kernels.use(False):
        ref = run()
    with kernels.use(True):
        got = run()
    assert len(ref.poses) > 10
    np.testing.assert_array_equal(got.poses, ref.poses)
    np.testing.assert_array_equal(got.quality, ref.quality)
    np.testing.assert_array_equal(got.seeds, ref.seeds)


@pytest.mark.parametrize("reach,subset", [(False, False), (True, True)])
def test_slab_points_match_numpy(mug, reach, subset):
    from grasp.geometry import DEFAULT_HAND
    from grasp.sampler.collision import PreparedCloud
    from grasp.sampler.config import SamplerConfig

    pts = mug[3]
    rng = np.random.default_rng(2)
    cloud = PreparedCloud(pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), np.ones(len(pts), bool), DEFAULT_HAND,
                          SamplerConfig(), (0.094, 0.08))
    G = 64
    origin = pts[rng.choice(len(pts), G)]
    height = rng.normal(size=(G, 3))
    height /= np.linalg.norm(height, axis=1, keepdims=True)
    U = np.cross(height, rng.normal(size=(G, 3)))
    U /= np.linalg.norm(U, axis=1, keepdims=True)
    V = np.cross(height, U)
    points = np.sort(rng.choice(len(pts), len(pts) // 3, replace=False)) if subset else None
    with kernels.use(False):
        ref = cloud.slab_pairs(origin, height, U, V, reach=reach, points=points)
    with kernels.use(True):
        got = cloud.slab_pairs(origin, height, U, V, reach=reach, points=points)
    assert len(ref[0]) > 1000
    for a, b in zip(got, ref):
        np.testing.assert_array_equal(a, b)


def test_frame_points_match_numpy(mug):
    from grasp.geometry import DEFAULT_HAND
    from grasp.sampler.collision import PreparedCloud
    from grasp.sampler.config import SamplerConfig

    pts = mug[3]
    rng = np.random.default_rng(4)
    cloud = PreparedCloud(pts, np.tile([0.0, 0.0, 1.0], (len(pts), 1)), np.ones(len(pts), bool), DEFAULT_HAND,
                          SamplerConfig(), (0.094, 0.08))
    axes = np.linalg.qr(rng.normal(size=(300, 3, 3)))[0]  # (K, 3, 3) orthonormal frames
    origin = pts[rng.choice(len(pts), 300)]
    with kernels.use(False):
        ref = cloud.hands(origin, axes, chunk=64)
    with kernels.use(True):
        got = cloud.hands(origin, axes)
    assert len(ref.X) > 10_000
    for a, b in [(got.X, ref.X), (got.Y, ref.Y), (got.starts, ref.starts), (got.hid, ref.hid),
                 (got.z_source[0], ref.z_source[0])]:
        np.testing.assert_array_equal(a, b)
    el = np.arange(0, len(ref.X), 7)
    for a, b in zip(got.take(el), ref.take(el)):
        np.testing.assert_array_equal(a, b)
