"""Flat, hand-after-hand arrays (the points each hand sees, one segment per hand) and their
per-hand reductions with ``ufunc.reduceat``; BLAS-free projections of a cloud on many axes."""
from __future__ import annotations

import numpy as np

__all__ = ["BIG", "project", "take_rows", "segments", "seg_min", "seg_max", "seg_count", "seg_sum"]

BIG = np.float32(1e3)  # added to masked-out coordinates (metres) before a min / max reduction


def project(axes: np.ndarray, PT: np.ndarray) -> np.ndarray:
    """``(K, N) float32`` coordinates ``axes (K, 3) . points`` of the points ``PT (3, N)``.

    Written out instead of ``axes @ PT``: with an inner dimension of 3 a BLAS call gains nothing,
    and a multi-threaded BLAS on a loaded machine spends more time waiting for its threads than
    computing (measured: half the sampler's time on 2 busy cores)."""
    out = axes[:, 0:1] * PT[0]
    out += axes[:, 1:2] * PT[1]
    out += axes[:, 2:3] * PT[2]
    return out


def take_rows(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``a[idx]``: the rows ``idx`` ``(M,)`` of ``a`` ``(N, ...)`` (``np.take``: the same values,
    several times faster than fancy indexing of rows, measured 38 ms against 10 ms for 200 000 rows
    of 3)."""
    return np.take(a, idx, axis=0)


def segments(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts ``(H,)`` and owner ids ``(T,)`` of consecutive segments of ``counts`` ``(H,)`` (> 0)."""
    starts = np.cumsum(counts) - counts
    return starts, np.repeat(np.arange(len(counts)), counts)


def seg_min(v, starts):
    return np.minimum.reduceat(v, starts)


def seg_max(v, starts):
    return np.maximum.reduceat(v, starts)


def seg_count(mask, starts):
    return np.add.reduceat(mask, starts, dtype=np.int64)


def seg_sum(v, starts):
    return np.add.reduceat(v, starts, dtype=np.float64)
