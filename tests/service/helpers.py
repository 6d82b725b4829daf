"""A real ``tog serve`` on 127.0.0.1 for tests and benches: started on a free port, ready when it says so.

The server is started with ``--port 0``; the constructor returns once it has written its startup line
(``tog serve: listening on http://127.0.0.1:PORT ...``) on stderr, which it does only after the
socket is bound and the graph is loaded. Every stderr line is kept (:attr:`TogServer.lines`) and can
be waited for (:meth:`TogServer.wait_for`): no sleeps.
"""
from __future__ import annotations

import http.client
import json
import os
import queue
import re
import secrets
import signal
import subprocess
import sys
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
READY = re.compile(r"tog serve: listening on (http://[^\s]+)")
START_TIMEOUT_S = 120.0


class TogServer:
    """``tog [--kg SPEC] serve --port 0 ARGS...`` in its own process group."""

    def __init__(self, spec: str | None, *args: str, token_dir: Path | None = None, env: dict | None = None,
                 expect_ready: bool = True, launcher: list[str] | None = None):
        self.token = None
        launcher = launcher or [sys.executable, "-m", "cli.main"]
        cmd = launcher + (["--kg", spec] if spec else []) + ["serve", "--port", "0", *args]
        if token_dir is not None:
            self.token = secrets.token_urlsafe(24)
            token_file = Path(token_dir) / "token"
            token_file.write_text(self.token + "\n")
            token_file.chmod(0o600)
            cmd += ["--token-file", str(token_file)]
        self.cmd = cmd
        self.proc = subprocess.Popen(cmd, cwd=ROOT, env={**os.environ, **(env or {})}, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     start_new_session=True)
        self.lines: list[str] = []
        self._queue: queue.Queue = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.url = None
        if expect_ready:
            line = self.wait_for(READY.pattern, START_TIMEOUT_S)
            self.url = READY.search(line).group(1)
            self.host, port = self.url.removeprefix("http://").rsplit(":", 1)
            self.port = int(port)

    @property
    def spec(self) -> str:
        return "tog+" + self.url

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)
            self._queue.put(line)
        self._queue.put(None)  # the process closed its output: it has exited

    def wait_for(self, pattern: str, timeout: float = START_TIMEOUT_S) -> str:
        """The next output line matching ``pattern`` (a regex); fails if the server exits first."""
        rx = re.compile(pattern)
        while True:
            try:
                line = self._queue.get(timeout=timeout)
            except queue.Empty:
                raise AssertionError(f"no line matching {pattern!r} within {timeout:.0f} s: {self.output()[-3000:]}")
            if line is None:
                self.proc.wait()
                raise AssertionError(f"server exited ({self.proc.returncode}) before {pattern!r}: {self.output()[-3000:]}")
            if rx.search(line):
                return line

    def exit_code(self, timeout: float = 60) -> int:
        self.proc.wait(timeout=timeout)
        self._reader.join(timeout=10)
        return self.proc.returncode

    def output(self) -> str:
        return "".join(self.lines)

    # ------------------------------------------------------------------ requests
    def request(self, method: str, path: str, body: bytes | str | None = None, headers: dict | None = None,
                token: bool | str = False, timeout: float = 60) -> tuple[int, dict, bytes]:
        """``(status, headers (lower-case names), body)``; ``token=True`` sends this server's token."""
        h = dict(headers or {})
        if token is True:
            h["Authorization"] = f"Bearer {self.token}"
        elif isinstance(token, str):
            h["Authorization"] = f"Bearer {token}"
        if isinstance(body, str):
            body = body.encode()
        conn = http.client.HTTPConnection(self.host, self.port, timeout=timeout)
        try:
            conn.request(method, path, body=body, headers=h)
            resp = conn.getresponse()
            return resp.status, {k.lower(): v for k, v in resp.getheaders()}, resp.read()
        finally:
            conn.close()

    def get_json(self, path: str, **kw) -> tuple[int, dict]:
        status, _, body = self.request("GET", path, **kw)
        return status, json.loads(body)

    def edit(self, ops: list, **kw) -> tuple[int, dict, dict]:
        """POST /v1/edits with this server's token: ``(status, JSON answer, headers)``."""
        kw.setdefault("token", True)
        headers = {"Content-Type": "application/json", **kw.pop("headers", {})}
        status, hdrs, body = self.request("POST", "/v1/edits", json.dumps(ops), headers=headers, **kw)
        return status, json.loads(body), hdrs

    def version(self) -> str:
        status, doc = self.get_json("/healthz")
        assert status == 200, doc
        return doc["version"]

    def clear(self) -> None:
        """Empty the served store (one atomic change through the service)."""
        import kg
        from kg.records import KGData

        g = kg.open(self.spec, token=self.token)
        g.backend.replace(KGData())
        g.close()

    # ------------------------------------------------------------------ ending
    def stop(self) -> int:
        """SIGTERM (graceful: in-flight requests finish, the store is closed), then wait."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.kill()
        return self.exit_code()

    def kill(self) -> None:
        """SIGKILL the whole process group (``kill -9``)."""
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait()
        self._reader.join(timeout=10)


def init_store(spec: str) -> None:
    """Fill a new store with the shipped ontology."""
    import kg

    g = kg.open(spec, create=True)
    g.replace(kg.open().data())
    g.close()


def service_over_empty_store(tmp: Path) -> TogServer:
    """A service with a token over a new, empty Oxigraph store (the backend conformance suite fills it)."""
    import kg

    kg.open(f"oxigraph:{tmp / 'store'}", create=True).close()
    return TogServer(f"oxigraph:{tmp / 'store'}", token_dir=tmp)
