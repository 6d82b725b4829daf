"""Concurrency on a real service over an Oxigraph store: writers are serialised and none is lost, reads go on."""
from __future__ import annotations

import http.client
import json
import threading

import kg
from kg import edit, graph_version

WRITERS, EDITS = 8, 100


def _client(server):
    return http.client.HTTPConnection(server.host, server.port, timeout=120)


def test_8_writers_x_100_edits_all_stored_while_reads_go_on(start, store):
    s = start(store)
    errors: list = []
    versions: set = set()
    done = threading.Event()
    reads = [0]

    def writer(w):
        conn = _client(s)  # one kept-alive connection per writer, one edit per request
        try:
            for i in range(EDITS):
                body = json.dumps([{"op": "add-task", "task": f"task_{w}_{i}", "label": f"task {w} {i}"}])
                conn.request("POST", "/v1/edits", body, {"Content-Type": "application/json",
                                                         "Authorization": f"Bearer {s.token}"})
                resp = conn.getresponse()
                doc = json.loads(resp.read())
                if resp.status != 200:
                    errors.append((w, i, resp.status, doc))
                    return
                versions.add(doc["version"])
        finally:
            conn.close()

    def reader():
        conn = _client(s)
        try:
            while not done.is_set():
                conn.request("GET", "/v1/affords/mug.n.04")
                resp = conn.getresponse()
                doc = json.loads(resp.read())
                if resp.status != 200 or [t["task"] for t in doc["tasks"]] != ["drink", "handover", "pour", "scoop"]:
                    errors.append(("read", resp.status, doc))
                    return
                reads[0] += 1
        finally:
            conn.close()

    writers = [threading.Thread(target=writer, args=(w,)) for w in range(WRITERS)]
    readers = [threading.Thread(target=reader) for _ in range(2)]
    for t in writers + readers:
        t.start()
    for t in writers:
        t.join()
    done.set()
    for t in readers:
        t.join()
    assert errors == []
    assert len(versions) == WRITERS * EDITS  # every edit made its own version
    assert reads[0] > 0
    status, health = s.get_json("/healthz")
    assert health["nodes"] == 155 + WRITERS * EDITS
    assert 0 < health["commits"] <= WRITERS * EDITS, health  # many edits shared a commit
    served = kg.open(s.spec).data()
    expected = {f"task_{w}_{i}" for w in range(WRITERS) for i in range(EDITS)}
    assert expected <= set(served.nodes)
    assert edit.validate(served) == []
    version = s.version()
    s.stop()
    stored = kg.open(store).data()  # durable: the store holds them after a restart
    assert expected <= set(stored.nodes) and graph_version.version(stored) == version


def test_concurrent_conditional_writes_on_one_version_let_exactly_one_through(start, store):
    s = start(store)
    version = s.version()
    results = []

    def write(i):
        status, doc, _ = s.edit([{"op": "add-task", "task": f"only_{i}"}], headers={"If-Match": f'"{version}"'})
        results.append(status)

    threads = [threading.Thread(target=write, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(results) == [200] + [412] * 7
    data = kg.open(s.spec).data()
    assert sum(n.startswith("only_") for n in data.nodes) == 1
