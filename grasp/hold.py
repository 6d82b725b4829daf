"""Test-only hold points: stop a long job at a known point so that a test can kill it there.

A job calls :func:`reached` at the points where it has just made durable progress (a checkpoint
written, a run finished, an object built). When the environment variable ``TOG_TEST_HOLD`` is
``EVENT:N`` (for example ``checkpoint:1``), the N-th time this process reaches ``EVENT`` it writes
one line ``tog-hold EVENT N`` to stderr and blocks until it is killed. A test reads that line from
the job's stderr and then sends ``SIGKILL``: the kill happens at exactly that point whatever the
machine's speed, instead of after a sleep. Without the variable, :func:`reached` only counts.
"""
from __future__ import annotations

import os
import sys
import threading

ENV = "TOG_TEST_HOLD"
MARKER = "tog-hold"

_counts: dict[str, int] = {}
_lock = threading.Lock()


def target() -> tuple[str, int] | None:
    """``(event, n)`` from ``TOG_TEST_HOLD``, or None when unset or malformed."""
    spec = os.environ.get(ENV, "")
    event, _, n = spec.rpartition(":")
    if not event or not n.isdigit():
        return None
    return event, int(n)


def reached(event: str) -> None:
    """Count one ``event``; hold forever when it is the one ``TOG_TEST_HOLD`` names."""
    with _lock:
        _counts[event] = count = _counts.get(event, 0) + 1
    if target() == (event, count):
        sys.stderr.write(f"{MARKER} {event} {count}\n")
        sys.stderr.flush()
        threading.Event().wait()  # until SIGKILL
