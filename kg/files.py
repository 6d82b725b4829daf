"""Files, written safely: the atomic writer, the writer lock and the cache folder (stdlib only).

    >>> from kg.files import atomic_write, atomic_open, cache_dir
    >>> atomic_write("out/result.json", json.dumps(doc))      # str (utf-8) or bytes
    >>> with atomic_open("table.npy", "wb") as fh:            # for writers that want a file object
    ...     np.save(fh, table)
    >>> cache_dir("embeddings")                               # $TOG_CACHE_DIR/embeddings, ...

A reader sees the old file or the new one, never a part: the data goes to a temporary file in
the same folder, is flushed and fsync'ed, then ``os.replace`` puts it in place (and the folder is
fsync'ed so the rename survives a power cut). A failure at any step removes the temporary file
and leaves the old one untouched. This module imports nothing heavy (``filelock`` only when a lock
is taken), so every package may use it.
"""
from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import IO, Iterator

from kg.errors import BackendError

LOCK_TIMEOUT_S = 30.0
TMP_MARK = ".tmp-"  # part of every temporary file's name: ``.NAME.tmp-PID-RANDOM``


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", *, encoding: str = "utf-8") -> Iterator[IO]:
    """Open a temporary file beside ``path`` (``mode`` ``"w"`` or ``"wb"``); on a clean exit it
    replaces ``path`` atomically, on an exception it is removed and ``path`` is left as it was.

    Missing parent folders are created. Yields the open file object.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode must be 'w' or 'wb', not {mode!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}{TMP_MARK}{os.getpid()}-{os.urandom(4).hex()}")
    try:
        with open(tmp, mode, **({} if "b" in mode else {"encoding": encoding})) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(path.parent)


def atomic_write(path: str | os.PathLike, data: str | bytes, *, encoding: str = "utf-8") -> Path:
    """Write ``data`` (text as ``encoding``, or bytes) to ``path`` atomically; returns the path."""
    with atomic_open(path, "wb" if isinstance(data, (bytes, bytearray, memoryview)) else "w", encoding=encoding) as fh:
        fh.write(data)
    return Path(path)


def _fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (best effort: not every OS or file system allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def cache_dir(*parts: str) -> Path:
    """tog's cache folder: ``$TOG_CACHE_DIR``, else ``$XDG_CACHE_HOME/tog``, else ``~/.cache/tog``;
    ``parts`` are joined below it (``cache_dir("embeddings")``). Nothing is created."""
    root = os.environ.get("TOG_CACHE_DIR")
    if not root:
        root = os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.join(Path.home(), ".cache"), "tog")
    return Path(root).joinpath(*parts)


@contextlib.contextmanager
def writer_lock(path: str | os.PathLike, timeout: float | None = None):
    """Hold ``PATH.lock`` while a file is rewritten (one writer at a time, the next one waits);
    raise :class:`~kg.errors.BackendError` after ``timeout`` seconds (default :data:`LOCK_TIMEOUT_S`)."""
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
