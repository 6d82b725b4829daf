"""Keep freed memory in the process heap (glibc), so that repeated large temporaries do not page-fault afresh.

A training step allocates and frees the same few large tensors every step (activations and
their gradients, megabytes each), and the grasp sampler does the same with its numpy arrays.
glibc serves such blocks with ``mmap`` and returns them to the system on ``free``; the next
block is new pages, which the kernel zeroes on their first touch. :func:`keep_freed_memory`
raises glibc's mmap and trim thresholds so that these blocks come from the heap and stay there.
Results are unchanged (only where memory comes from: a dataset build and training runs are
byte-identical with it); the process keeps its peak heap. Measured on the 2-core development VM:
forward + backward of a ``fast`` training step about a fifth faster, the procedural dataset's
per-object build about a quarter, the tabletop sampler about a tenth.

On another C library (musl, macOS) it does nothing.
"""
from __future__ import annotations

import ctypes

_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3  # <malloc.h>
_done = False


def keep_freed_memory(mmap_threshold: int = 1 << 30, trim_threshold: int = (1 << 31) - 1,
                      top_pad: int = 64 << 20) -> bool:
    """Serve blocks up to ``mmap_threshold`` bytes from the heap, return heap memory to the
    system only above ``trim_threshold`` bytes free at its top, grow it ``top_pad`` bytes at a
    time. Once per process; True when the C library took the settings."""
    global _done
    if _done:
        return True
    try:
        mallopt = ctypes.CDLL(None).mallopt  # the C library the interpreter runs on
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    # an older glibc caps the mmap threshold at 32 MiB (it refuses larger values)
    ok = mallopt(_M_MMAP_THRESHOLD, mmap_threshold) == 1 or mallopt(_M_MMAP_THRESHOLD, 32 << 20) == 1
    ok = ok and mallopt(_M_TRIM_THRESHOLD, trim_threshold) == 1 and mallopt(_M_TOP_PAD, top_pad) == 1
    _done = ok
    return ok
