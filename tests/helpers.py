"""Test helpers: a real Oxigraph SPARQL server on 127.0.0.1, small generated datasets, jobs
held at a known point (``grasp.hold``) to be killed there."""
from __future__ import annotations

import os
import pickle
import signal
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path


def load_script(path: Path):
    """A script that is not in a package (``scripts/``, ``bench/``), imported as a module from its file."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(Path(path).stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class OxigraphServer:
    """``oxigraph serve`` (the PyPI ``oxigraph`` package) on a free loopback port."""

    def __init__(self, location: Path):
        exe = shutil.which("oxigraph") or str(Path(sys.executable).with_name("oxigraph"))
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc = subprocess.Popen(
            [exe, "serve", "--location", str(location), "--bind", f"127.0.0.1:{self.port}"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        )
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"oxigraph serve exited: {self.proc.stderr.read().decode()}")
            try:
                urllib.request.urlopen(self.url + "/query?query=ASK%7B%7D", timeout=1).read()
                return
            except OSError:
                time.sleep(0.05)
        self.stop()
        raise RuntimeError("oxigraph serve did not start within 20 s")

    def clear(self) -> None:
        req = urllib.request.Request(self.url + "/update", data=b"update=DROP%20ALL", method="POST",
                                     headers={"Content-Type": "application/x-www-form-urlencoded"})
        urllib.request.urlopen(req, timeout=10).read()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


class HeldJob:
    """A ``tog`` job started in its own process group with ``TOG_TEST_HOLD=EVENT:N``.

    The constructor returns once the job has reached that point and holds there (it has written
    the hold line on stderr); :meth:`kill` then sends ``SIGKILL`` to the whole group (workers
    included). If the job ends without reaching the point, the constructor fails with its stderr.
    """

    def __init__(self, cmd: list[str], event: str, n: int = 1, cwd: Path | None = None):
        env = dict(os.environ, TOG_TEST_HOLD=f"{event}:{n}")
        self.proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     text=True, start_new_session=True)
        seen = []
        expected = f"tog-hold {event} {n}"
        for line in self.proc.stderr:  # blocks until the job writes a line or exits
            if line.strip() == expected:
                return
            seen.append(line)
        self.proc.wait()
        raise AssertionError(f"job ended (exit {self.proc.returncode}) before {event}:{n}: {''.join(seen)[-2000:]}")

    def kill(self) -> None:
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait()
        self.proc.stderr.close()


def write_misc_pkl(root: Path, counts: dict[str, int]) -> Path:
    """A miniature TaskGrasp ``misc.pkl``: one object per instance of each class, named like the release."""
    name2wn = {}
    i = 0
    for synset, n in sorted(counts.items()):
        for _ in range(n):
            i += 1
            name2wn[f"{i:03d}_{synset.split('.')[0]}"] = synset
    wn2name = {v: k.split("_", 1)[1] for k, v in name2wn.items()}
    d = root / "taskgrasp"
    d.mkdir(parents=True, exist_ok=True)
    with open(d / "misc.pkl", "wb") as fh:
        pickle.dump((wn2name, {}, {}, name2wn), fh, protocol=2)
    return root
