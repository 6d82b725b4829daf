"""The served graph: immutable snapshots per version, and one writer that commits edits in groups.

Reads never touch the store: each graph version is a :class:`Snapshot` (the records, a
``KnowledgeGraph`` over them, the answers computed so far), replaced whole after each commit.
A remote store (a SPARQL endpoint others may write to) is re-read when the snapshot is older than
the refresh interval; a store that cannot be read makes requests fail with 503 until it can.

Writes are serialised by one writer thread. It takes every edit request waiting in its queue,
computes each one on the graph the previous ones left (each all-or-nothing; a bad one fails alone),
and stores the group's net change with **one** ``backend.apply`` (one transaction): under load many
requests share one commit, and none is lost. Each request answers the version its change made.
A group is the requests waiting when the writer is free, plus those arriving less than 5 ms apart
right after (at most 50 ms): concurrent writers that just got their answers share the next commit.
"""
from __future__ import annotations

import concurrent.futures
import logging
import queue
import threading
import time
from dataclasses import dataclass, field

from kg import graph_version
from kg.errors import ReadOnlyError, TogError
from kg.records import ChangeSet, KGData
from service.config import ServiceConfig
from service.errors import ServiceError

log = logging.getLogger("tog.service")
_STOP = object()
GROUP_GAP_S = 0.005  # a request arriving within this long of the previous one joins its commit
GROUP_MAX_WAIT_S = 0.05  # a commit never waits longer than this for more requests


@dataclass
class Snapshot:
    """One version of the graph, never modified once published."""

    data: KGData
    value: int  # graph_version.digest(data)
    where: str  # the backend's description
    loaded_at: float = field(default_factory=time.monotonic)
    answers: dict = field(default_factory=dict)  # key -> Answer or an asyncio.Future being computed
    http: dict = field(default_factory=dict)  # (path, query string, Accept) -> ready ASGI messages
    _graph: object = None
    _mirror: object = None
    _lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def version(self) -> str:
        return graph_version.text(self.value)

    @property
    def graph(self):
        """A ``KnowledgeGraph`` answering from this snapshot's records only."""
        if self._graph is None:
            import kg
            from kg.backends.frozen import FrozenBackend

            self._graph = kg.KnowledgeGraph(FrozenBackend(self.data, self.where))
        return self._graph

    def sparql_mirror(self):
        """An in-memory RDF copy of the records, for stores without SPARQL (built once per version)."""
        with self._lock:
            if self._mirror is None:
                import kg

                mirror = kg.open("rdflib")
                mirror.replace(self.data)
                self._mirror = mirror
            return self._mirror


@dataclass
class _EditRequest:
    ops: list
    if_match: list[str] | None
    future: concurrent.futures.Future = field(default_factory=concurrent.futures.Future)


class GraphState:
    """The backend, its current snapshot and the writer."""

    def __init__(self, config: ServiceConfig):
        import kg

        self.config = config
        self.started = time.monotonic()
        self.backend = kg.open(config.spec, **config.kg_options).backend
        self.where = self.backend.describe()
        try:
            self.backend.check_writable()
            self.store_writable = True
        except ReadOnlyError as exc:
            self.store_writable = False
            self.read_only_reason = str(exc)
        self.refresh = config.refresh_interval(self.backend.name)
        self.last_error: str | None = None
        self.commits = 0
        self._snap: Snapshot | None = None
        self._backend_lock = threading.Lock()  # one backend call at a time (reload, commit, native SPARQL)
        self._queue: queue.Queue = queue.Queue()
        self._writer: threading.Thread | None = None

    # ------------------------------------------------------------------ reads
    def fresh_snapshot(self) -> Snapshot | None:
        """The current snapshot when it needs no re-read (no I/O; for the event loop), else None."""
        snap = self._snap
        if snap is None or (self.refresh is not None and time.monotonic() - snap.loaded_at > self.refresh):
            return None
        return snap

    def snapshot(self) -> Snapshot:
        """The current snapshot, re-read from the store when due (blocking; raises the store's error)."""
        snap = self.fresh_snapshot()
        if snap is not None:
            return snap
        with self._backend_lock:
            snap = self.fresh_snapshot()  # another thread may have just re-read it
            if snap is not None:
                return snap
            try:
                data = self.backend.load()
            except TogError as exc:
                self.last_error = str(exc)
                raise
            self.last_error = None
            value = graph_version.digest(data)
            old = self._snap
            if old is not None and old.value == value:
                old.loaded_at = time.monotonic()  # unchanged: keep its answers
                return old
            if old is not None:
                log.info("the store changed outside the service: version %s", graph_version.text(value))
            self._snap = Snapshot(data, value, self.where)
            return self._snap

    def sparql(self, query: str):
        """Run a SPARQL query (never an update): on the store when it speaks SPARQL, else on a mirror."""
        snap = self.snapshot()
        if self.backend.supports_sparql:
            with self._backend_lock:
                return snap, self.backend.sparql(query)
        return snap, snap.sparql_mirror().sparql(query)

    def uptime(self) -> float:
        return time.monotonic() - self.started

    # ------------------------------------------------------------------ writes
    def start(self) -> None:
        try:
            snap = self.snapshot()
            log.info("serving %s, version %s (%d nodes, %d edges)", self.where, snap.version,
                     len(snap.data.nodes), len(snap.data.edges))
        except TogError as exc:
            log.warning("the store is unavailable (%s); requests answer 503 until it is back", exc)
        self._writer = threading.Thread(target=self._writer_loop, name="tog-writer", daemon=True)
        self._writer.start()

    def stop(self) -> None:
        if self._writer is not None:
            self._queue.put(_STOP)
            self._writer.join(timeout=60)
            self._writer = None
        with self._backend_lock:
            self.backend.close()

    def submit(self, ops: list, if_match: list[str] | None) -> concurrent.futures.Future:
        """Queue one edit request; the future gives its result dict or raises its error."""
        if not self.store_writable:
            raise ReadOnlyError(self.read_only_reason)
        req = _EditRequest(ops, if_match)
        self._queue.put(req)
        return req.future

    def _writer_loop(self) -> None:
        while True:
            first = self._queue.get()
            if first is _STOP:
                return
            batch = [first]
            stop = False
            deadline = time.monotonic() + GROUP_MAX_WAIT_S
            while len(batch) < self.config.max_batch:
                # group commit: keep collecting while requests arrive close together (writers that
                # just got their answer send their next edit within a few milliseconds)
                wait = min(GROUP_GAP_S, deadline - time.monotonic())
                try:
                    item = self._queue.get(timeout=wait) if wait > 0 else self._queue.get_nowait()
                except queue.Empty:
                    break
                if item is _STOP:
                    stop = True
                    break
                batch.append(item)
            try:
                self._commit(batch)
            except BaseException as exc:  # never leave a request waiting
                log.error("commit failed", exc_info=exc)
                for req in batch:
                    if not req.future.done():
                        req.future.set_exception(exc)
            if stop:
                return

    def _commit(self, batch: list[_EditRequest]) -> None:
        from grasp import hold
        from kg import edit_ops

        try:
            snap = self.snapshot()
        except TogError as exc:
            for req in batch:
                req.future.set_exception(exc)
            return
        data, value = snap.data, snap.value
        done: list[tuple[_EditRequest, dict]] = []
        for req in batch:
            if req.if_match is not None and not _matches(req.if_match, graph_version.text(value)):
                current = graph_version.text(value)
                req.future.set_exception(ServiceError(
                    412, f"the graph is at version {current}, not {', '.join(req.if_match)}: re-read it and retry",
                    headers={"ETag": f'"{current}"'}, kind="PreconditionFailed", version=current))
                continue
            try:
                plan = edit_ops.plan(data, req.ops)
            except Exception as exc:  # this request fails alone
                req.future.set_exception(exc)
                continue
            value = graph_version.advance(value, plan.changes)
            data = plan.after
            done.append((req, {"version": graph_version.text(value), "changed": bool(plan.changes),
                               "ops": plan.reports}))
        if data is not snap.data:
            net = ChangeSet.replace_all(snap.data, data)
            if net:
                log.info("commit: %d request(s), %d records removed, %d added", len(done),
                         len(net.remove_nodes) + len(net.remove_edges), len(net.add_nodes) + len(net.add_edges))
                hold.reached("serve-commit")
                try:
                    with self._backend_lock:
                        self.backend.apply(net)
                except Exception as exc:
                    if isinstance(exc, TogError):
                        self.last_error = str(exc)
                    for req, _ in done:
                        req.future.set_exception(exc)
                    return
                hold.reached("serve-committed")
                self.commits += 1
                self._snap = Snapshot(data, value, self.where)
                log.info("committed version %s", graph_version.text(value))
        for req, result in done:
            req.future.set_result(result)


def _matches(tags: list[str], version: str) -> bool:
    return any(t == "*" or t == version for t in tags)


def parse_etags(header: str | None) -> list[str] | None:
    """``'"a", "b"'`` -> ``['a', 'b']``; ``*`` stays ``*``; weak tags (``W/"..."``) never match a write."""
    if header is None:
        return None
    tags = []
    for part in header.split(","):
        part = part.strip()
        if part == "*":
            tags.append("*")
        elif part.startswith('"') and part.endswith('"') and len(part) >= 2:
            tags.append(part[1:-1])
        elif part.startswith("W/"):
            tags.append("\x00weak")  # a weak tag cannot satisfy If-Match (RFC 9110, strong comparison)
        elif part:
            tags.append(part)  # lenient: an unquoted version
    return tags or None
