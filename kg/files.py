"""Writer locks for ontology files: one writer at a time, the next one waits (then fails clearly)."""
from __future__ import annotations

import contextlib
from pathlib import Path

from kg.errors import BackendError

LOCK_TIMEOUT_S = 30.0


@contextlib.contextmanager
def writer_lock(path: str | Path, timeout: float | None = None):
    """Hold ``PATH.lock`` while a file is rewritten; raise :class:`BackendError` after ``timeout``
    seconds (default :data:`LOCK_TIMEOUT_S`)."""
    from filelock import FileLock, Timeout

    timeout = LOCK_TIMEOUT_S if timeout is None else timeout
    lock = FileLock(str(path) + ".lock", timeout=timeout)
    try:
        lock.acquire()
    except Timeout:
        raise BackendError(f"{path} is locked by another writer (waited {timeout:.0f} s)") from None
    try:
        yield
    finally:
        lock.release()
