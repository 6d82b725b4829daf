"""Fault injection: a failed or killed edit leaves the previous ontology intact, on every kind of store."""
from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

import kg
from kg import edit
from kg.errors import BackendError, EndpointError
from tests.helpers import OxigraphServer

ROOT = Path(__file__).resolve().parents[2]


def _init(spec):
    g = kg.open(spec, create=True)
    g.replace(kg.open().data())
    g.close()


@pytest.mark.parametrize("kind", ["networkx", "rdflib"])
def test_disk_full_during_write_leaves_file_intact(tmp_path, monkeypatch, kind):
    f = tmp_path / "my.ttl"
    spec = str(f) if kind == "networkx" else f"rdflib:{f}"
    _init(spec)
    before = f.read_bytes()
    g = kg.open(spec)

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError, match="No space left"):
        g.apply(edit.add_task(g.data(), "chop"))
    monkeypatch.undo()
    assert f.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name] == []
    assert "chop" not in kg.open(spec).data().nodes


def test_kill_9_between_write_and_rename_leaves_file_intact(tmp_path):
    f = tmp_path / "my.ttl"
    _init(str(f))
    before = f.read_bytes()
    code = (
        "import os, signal, kg\nfrom kg import edit\n"
        "os.replace = lambda *a: os.kill(os.getpid(), signal.SIGKILL)\n"
        f"g = kg.open({str(f)!r})\ng.apply(edit.add_task(g.data(), 'chop'))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT)
    assert r.returncode == -signal.SIGKILL
    assert f.read_bytes() == before
    assert kg.open(str(f)).stats()["edges"] == 799


def test_kill_9_during_store_transactions_never_leaves_half_a_change(tmp_path):
    store = tmp_path / "store"
    _init(f"oxigraph:{store}")
    # the child alternates between the 799-edge graph and one with 200 more edges, forever
    code = (
        "import kg\nfrom kg.records import Edge\n"
        f"g = kg.open('oxigraph:{store}')\nbase = g.data()\nbig = base.copy()\n"
        "tasks = sorted(n for n, x in base.nodes.items() if x.type == 'task')\n"
        "classes = sorted(n for n, x in base.nodes.items() if x.type == 'class')\n"
        "for i in range(200):\n    big.add_edge(Edge(classes[i % 75], 'used_for', tasks[i % 56], 'generated:x', 0.5))\n"
        "print('ready', flush=True)\n"
        "i = 0\n"
        "while True:\n    print('replacing', i, flush=True)\n    g.replace(big if i % 2 == 0 else base)\n    i += 1\n"
    )
    # killed while its n-th transaction is under way (it announced it and began it): the point of
    # the kill is set by the child's progress, not by a sleep
    for n in (1, 2, 5):
        child = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE, text=True)
        assert child.stdout.readline().strip() == "ready"
        for _ in range(n):
            assert child.stdout.readline().startswith("replacing")
        child.send_signal(signal.SIGKILL)
        child.wait()
        g = kg.open(f"oxigraph:{store}")
        edges = len(g.data().edges)  # records: 799 curated (+ 200 generated)
        problems = edit.validate(g.data())
        g.close()
        assert edges in (799, 999), edges  # one whole graph or the other
        assert problems == []


def test_endpoint_down_changes_nothing(tmp_path):
    location = tmp_path / "server"
    server = OxigraphServer(location)
    try:
        _init(server.url)
        g = kg.open(server.url)
        data = g.data()
        server.stop()
        with pytest.raises(EndpointError, match="cannot reach"):
            g.apply(edit.add_task(data, "chop"))
    finally:
        server.stop()
    server = OxigraphServer(location)  # the same data folder, restarted
    try:
        g = kg.open(server.url)
        assert g.stats()["edges"] == 799 and "chop" not in g.data().nodes
    finally:
        server.stop()


def test_second_writer_waits_and_keeps_the_first_writers_change(tmp_path):
    f = tmp_path / "my.ttl"
    _init(str(f))
    mine = kg.open(str(f))
    mine.data()  # read before the other writer
    code = (
        "import time, kg\nfrom kg import edit\nfrom kg.files import writer_lock\n"
        f"g = kg.open({str(f)!r})\nchange = edit.add_task(g.data(), 'alpha')\n"
        f"with writer_lock({str(f)!r}):\n    print('locked', flush=True)\n    sys.stdin.readline()\n"
        "g.apply(change)\nprint('done', flush=True)\n"
    )
    code = "import sys\n" + code
    other = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             text=True)
    assert other.stdout.readline().strip() == "locked"
    writer = threading.Thread(target=lambda: mine.apply(edit.add_task(mine.data(), "beta")))
    writer.start()
    writer.join(0.5)
    assert writer.is_alive()  # it cannot have finished: the other process holds the lock until told
    other.stdin.write("release\n")  # the other writer releases the lock, then applies its own change
    other.stdin.flush()
    writer.join()
    assert other.stdout.readline().strip() == "done"
    other.wait()
    names = kg.open(str(f)).data().nodes
    assert "alpha" in names and "beta" in names


def test_locked_file_fails_clearly_after_the_timeout(tmp_path, monkeypatch):
    from kg import files

    f = tmp_path / "my.ttl"
    _init(str(f))
    holder = subprocess.Popen(
        [sys.executable, "-c",
         f"import sys\nfrom kg.files import writer_lock\nwith writer_lock({str(f)!r}):\n    print('x', flush=True)\n    sys.stdin.read()"],
        cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)  # holds the lock until killed
    try:
        assert holder.stdout.readline().strip() == "x"
        monkeypatch.setattr(files, "LOCK_TIMEOUT_S", 0.5)
        g = kg.open(str(f))
        with pytest.raises(BackendError, match="locked by another writer"):
            g.apply(edit.add_task(g.data(), "chop"))
    finally:
        holder.kill()
        holder.wait()
    assert "chop" not in kg.open(str(f)).data().nodes
