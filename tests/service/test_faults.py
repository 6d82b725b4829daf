"""Faults: kill -9 of the server around a commit, restarts, and the store's endpoint going down and coming back.

The kills happen at known points of the writer (``TOG_TEST_HOLD``: ``serve-commit`` just before the
group's transaction, ``serve-committed`` right after it, before any answer), never after a sleep.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

import kg
from kg import edit, edit_ops, graph_version
from tests.helpers import free_port
from tests.service.helpers import TogServer

BATCH = [{"op": "add-task", "task": "chop", "like": "cut"}, {"op": "link", "head": "mug", "task": "chop"},
         {"op": "add-class", "synset": "cleaver"}, {"op": "remove-task", "task": "lock"}]


def _store_state(spec):
    g = kg.open(spec)
    data = g.data()
    g.close()
    return data


def _post_in_background(server, ops):
    """Send an edit from a thread (its answer never comes if the server is killed)."""
    result = {}

    def run():
        try:
            result["answer"] = server.edit(ops)
        except OSError as exc:
            result["error"] = exc

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t, result


@pytest.mark.parametrize("point, outcome", [("serve-commit", "previous"), ("serve-committed", "new")])
def test_kill_9_around_a_commit_leaves_the_previous_or_the_new_graph(tmp_path, store, point, outcome):
    before = _store_state(store)
    expected_new = edit_ops.plan(before, BATCH).after
    server = TogServer(store, token_dir=tmp_path, env={"TOG_TEST_HOLD": f"{point}:1"})
    try:
        thread, result = _post_in_background(server, BATCH)
        server.wait_for(f"tog-hold {point} 1")
        server.kill()  # kill -9 at that point of the write
        thread.join(timeout=60)
        assert "answer" not in result or result["answer"][0] != 200
    finally:
        server.kill()
    after = _store_state(store)
    want = before if outcome == "previous" else expected_new
    assert after.nodes == want.nodes and after.edges == want.edges  # all of the change or none of it
    assert edit.validate(after) == []
    restarted = TogServer(store, token_dir=tmp_path)  # a restart serves that same graph
    try:
        assert restarted.version() == graph_version.version(want)
        status, doc = restarted.get_json("/v1/affords/mug.n.04")
        assert ("chop" in [t["task"] for t in doc["tasks"]]) == (outcome == "new")
        assert restarted.edit([{"op": "add-task", "task": "whittle"}])[0] == 200  # and takes edits again
    finally:
        restarted.stop()


def test_kill_9_in_a_stream_of_commits_never_leaves_half_a_group(tmp_path, store):
    """Several writers' requests share commits; a kill at the third commit leaves whole groups only."""
    server = TogServer(store, token_dir=tmp_path, env={"TOG_TEST_HOLD": "serve-commit:3"})
    answered = []
    lock = threading.Lock()

    def writer(w):
        for i in range(6):
            try:
                status, doc, _ = server.edit([{"op": "add-task", "task": f"w{w}_{i}"},
                                              {"op": "link", "head": "mug", "task": f"w{w}_{i}"}])
            except OSError:
                return
            if status != 200:
                return
            with lock:
                answered.append(f"w{w}_{i}")

    threads = [threading.Thread(target=writer, args=(w,), daemon=True) for w in range(4)]
    try:
        for t in threads:
            t.start()
        server.wait_for("tog-hold serve-commit 3")
        server.kill()
        for t in threads:
            t.join(timeout=60)
    finally:
        server.kill()
    data = _store_state(store)
    added = sorted(n for n in data.nodes if n.startswith("w") and "_" in n and data.nodes[n].type == "task")
    assert set(answered) <= set(added)  # every answered edit is stored
    for task in added:  # and each stored request is whole: its task and its link
        assert ("mug.n.04", "used_for", task, "user") in data.edges
    assert edit.validate(data) == []
    assert server.output().count("committed version") == 2 and len(added) >= 2  # two commits made it, not the third


def _oxigraph(location: Path, port: int) -> subprocess.Popen:
    exe = shutil.which("oxigraph") or str(Path(sys.executable).with_name("oxigraph"))
    return subprocess.Popen([exe, "serve", "--location", str(location), "--bind", f"127.0.0.1:{port}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _wait_up(server: TogServer) -> dict:
    """Poll /healthz until the store answers (a condition, not a sleep); bounded by the server's life."""
    import time

    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        status, doc = server.get_json("/healthz")
        if status == 200:
            return doc
        assert server.proc.poll() is None
        time.sleep(0.05)  # poll interval (the condition above is what is waited for)
    raise AssertionError("the store did not come back within 60 s")


def _stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    proc.wait(timeout=30)


def test_store_endpoint_down_gives_503_and_recovers(tmp_path):
    location = tmp_path / "oxigraph"
    port = free_port()
    endpoint = _oxigraph(location, port)
    url = f"http://127.0.0.1:{port}"
    try:
        _wait_endpoint(url, endpoint)
        g = kg.open(url)
        g.replace(kg.open().data())
        server = TogServer(url, "--refresh", "0", token_dir=tmp_path)
        try:
            version = server.version()
            assert server.get_json("/v1/affords/mug")[0] == 200
            _stop(endpoint)
            status, doc = server.get_json("/healthz")
            assert status == 503 and doc["status"] == "unavailable" and "cannot reach" in doc["error"]
            status, doc = server.get_json("/v1/affords/mug")
            assert status == 503 and "cannot reach" in doc["error"]
            status, doc, _ = server.edit([{"op": "add-task", "task": "chop"}])
            assert status == 503
            endpoint = _oxigraph(location, port)  # the same data, the same address
            doc = _wait_up(server)
            assert doc["version"] == version  # nothing changed while it was down
            assert server.get_json("/v1/affords/mug")[0] == 200
            status, doc, _ = server.edit([{"op": "add-task", "task": "chop"}])
            assert status == 200 and server.version() == doc["version"] != version
        finally:
            server.stop()
    finally:
        _stop(endpoint)


def test_the_service_starts_while_its_store_is_down(tmp_path):
    location = tmp_path / "oxigraph"
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    server = TogServer(url, "--refresh", "0", token_dir=tmp_path)  # nothing listens there yet
    endpoint = None
    try:
        assert "version unavailable" in server.output()
        status, doc = server.get_json("/healthz")
        assert status == 503 and doc["backend"].endswith(f"127.0.0.1:{port}/query")
        endpoint = _oxigraph(location, port)
        _wait_endpoint(url, endpoint)
        g = kg.open(url)
        g.replace(kg.open().data())
        assert _wait_up(server)["nodes"] == 155
        assert json.loads(server.request("GET", "/v1/affords/mug")[2])["node"] == "mug.n.04"
    finally:
        server.stop()
        if endpoint is not None:
            _stop(endpoint)


def _wait_endpoint(url: str, proc: subprocess.Popen) -> None:
    import time
    import urllib.request

    deadline = time.monotonic() + 30
    while True:
        try:
            urllib.request.urlopen(url + "/query?query=ASK%7B%7D", timeout=2).read()
            return
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                raise AssertionError("oxigraph serve did not start")
            time.sleep(0.05)  # poll interval
