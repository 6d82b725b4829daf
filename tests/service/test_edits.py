"""POST /v1/edits on a real service over an Oxigraph store: operations, atomicity, versions, If-Match, bad input."""
from __future__ import annotations

import json

import pytest

import kg
from kg import edit, graph_version


def _local(spec):
    g = kg.open(spec)
    data = g.data()
    g.close()
    return data


def test_every_operation_round_trips_and_survives_a_restart(start, store, tmp_path):
    s = start(store)
    status, doc, headers = s.edit([
        {"op": "add-task", "task": "chop", "like": "cut"},
        {"op": "link", "head": "mug", "task": "chop"},
        {"op": "add-class", "synset": "cleaver"},
        {"op": "import-edges", "name": "comet", "rows": [
            ["cleaver.n.01", "UsedFor", "to chop vegetables", 0.9],
            {"head": "a ladle", "relation": "UsedFor", "tail": "pour", "score": 0.7},
            ["teapot", "UsedFor", "pour", 0.8]]},
    ])
    assert status == 200, doc
    assert headers["etag"] == f'"{doc["version"]}"' and doc["version"] == s.version()
    reports = doc["ops"]
    assert reports[0]["added_nodes"] == ["chop"] and reports[1]["added_edges"] == [["mug.n.04", "used_for", "chop", "user"]]
    assert reports[2]["added_nodes"][0] == "cleaver.n.01"
    assert reports[3]["imported"] == 2 and [u["line"] for u in reports[3]["unresolved"]] == [3]
    status, aff = s.get_json("/v1/affords/mug")
    assert "chop" in [t["task"] for t in aff["tasks"]]
    status, doc, _ = s.edit([{"op": "unlink", "head": "mug.n.04", "task": "chop"},
                             {"op": "remove-class", "class": "cleaver.n.01"}, {"op": "remove-task", "task": "chop"}])
    assert status == 200, doc
    version = doc["version"]
    s.stop()
    data = _local(store)
    assert graph_version.version(data) == version  # what the service answered is what the store holds
    assert "chop" not in data.nodes and "cleaver.n.01" not in data.nodes
    assert ("ladle.n.01", "used_for", "pour", "generated:comet") in data.edges
    assert data.edges[("ladle.n.01", "used_for", "pour", "generated:comet")].evidence == "import:comet.jsonl:2"
    assert edit.validate(data) == []


def test_a_failing_operation_leaves_the_whole_request_unapplied(start, store):
    s = start(store)
    before = s.version()
    status, doc, _ = s.edit([{"op": "add-task", "task": "chop"}, {"op": "link", "head": "mug", "task": "chop"},
                             {"op": "link", "head": "mug", "task": "teleport"}])
    assert status == 404 and doc["op"] == 2 and "teleport" in doc["error"]
    assert s.version() == before
    status, doc, _ = s.edit([{"op": "add-task", "task": "chop"}, {"op": "add-task", "task": "chop"}])
    assert status == 409 and doc["op"] == 1 and "already exists" in doc["error"]
    assert s.version() == before and s.get_json("/v1/nodes/chop")[0] == 404
    s.stop()
    assert graph_version.version(_local(store)) == before


def test_if_match_gives_optimistic_concurrency(start, store):
    s = start(store)
    status, headers, _ = s.request("GET", "/v1/affords/mug")
    etag = headers["etag"]
    status, doc, _ = s.edit([{"op": "add-task", "task": "chop"}], headers={"If-Match": etag})
    assert status == 200
    status, doc, headers = s.edit([{"op": "add-task", "task": "whittle"}], headers={"If-Match": etag})  # stale
    assert status == 412 and doc["version"] == s.version() and headers["etag"] == f'"{s.version()}"'
    assert s.get_json("/v1/nodes/whittle")[0] == 404
    status, doc, _ = s.edit([{"op": "add-task", "task": "whittle"}], headers={"If-Match": f'"{s.version()}"'})
    assert status == 200
    assert s.edit([{"op": "remove-task", "task": "whittle"}], headers={"If-Match": "*"})[0] == 200
    assert s.edit([{"op": "add-task", "task": "whittle"}], headers={"If-Match": f'W/"{s.version()}"'})[0] == 412


def test_read_answers_follow_each_new_version(start, store):
    s = start(store)
    v0 = s.version()
    assert [t["task"] for t in s.get_json("/v1/affords/mug.n.04")[1]["tasks"]] == ["drink", "handover", "pour", "scoop"]
    status, doc, _ = s.edit([{"op": "unlink", "head": "mug.n.04", "task": "pour"}])
    assert status == 200 and doc["version"] != v0
    status, headers, body = s.request("GET", "/v1/affords/mug.n.04")  # the cached answer of v0 is not served
    assert headers["etag"] == f'"{doc["version"]}"'
    assert [t["task"] for t in json.loads(body)["tasks"]] == ["drink", "handover", "scoop"]
    assert s.request("GET", "/v1/affords/mug.n.04", headers={"If-None-Match": f'"{v0}"'})[0] == 200


@pytest.mark.parametrize("body, status, words", [
    (b"[{\"op\": \"link\"", 400, "not JSON"),
    (b"{\"op\": \"link\"}", 422, "list"),
    (b"[]", 422, "list"),
    (b"[{\"op\": \"teleport\"}]", 422, "invalid operations"),
    (b"[{\"op\": \"link\", \"head\": \"mug\"}]", 422, "task"),
    (b"[{\"op\": \"add-edge\", \"edge\": {\"head\": \"mug.n.04\", \"relation\": \"used_for\", \"tail\": \"pour\", "
     b"\"source\": \"x\", \"score\": 7}}]", 422, "score"),
    (b"[{\"op\": \"add-edge\", \"edge\": {\"head\": \"mug.n.04\", \"relation\": \"used_for\", \"tail\": \"nowhere\", "
     b"\"source\": \"x\"}}]", 422, "unknown node"),
])
def test_malformed_edits_are_refused_as_json(start, store, body, status, words):
    s = start(store)
    before = s.version()
    got, headers, raw = s.request("POST", "/v1/edits", body, headers={"Content-Type": "application/json"}, token=True)
    doc = json.loads(raw)
    assert got == status and headers["content-type"] == "application/json" and words in doc["error"], doc
    assert s.version() == before


def test_oversize_bodies_are_413(start, store):
    s = start(store, "--max-body", "2000")
    big = json.dumps([{"op": "add-task", "task": f"t{i}"} for i in range(200)])
    status, _, raw = s.request("POST", "/v1/edits", big, headers={"Content-Type": "application/json"}, token=True)
    assert status == 413 and "limit of 2000 bytes" in json.loads(raw)["error"]
    # without a Content-Length (chunked upload): counted as it streams
    import http.client

    conn = http.client.HTTPConnection(s.host, s.port, timeout=30)
    conn.putrequest("POST", "/v1/edits")
    conn.putheader("Content-Type", "application/json")
    conn.putheader("Authorization", f"Bearer {s.token}")
    conn.putheader("Transfer-Encoding", "chunked")
    conn.endheaders()
    chunk = big.encode()[:1500]
    for _ in range(3):
        conn.send(f"{len(chunk):x}\r\n".encode() + chunk + b"\r\n")
    conn.send(b"0\r\n\r\n")
    resp = conn.getresponse()
    assert resp.status == 413 and "limit" in json.loads(resp.read())["error"]
    conn.close()
    assert s.get_json("/v1/nodes/t0")[0] == 404


def test_the_shipped_ontology_is_read_only_even_with_a_token(start):
    s = start(None)
    status, doc, _ = s.edit([{"op": "add-task", "task": "chop"}])
    assert status == 403 and "read-only" in doc["error"] and "kg init" in doc["error"]


def test_the_client_backend_edits_through_the_service(start, store):
    s = start(store)
    g = kg.open(s.spec, token=s.token)
    g.apply(edit.add_task(g.data(), "chop", like="cut"))
    g.apply(edit.link(g.data(), "mug.n.04", "chop"))
    assert g.backend.version == s.version()
    assert "chop" in [a.task for a in kg.open(s.spec).affords("mug")]
    with pytest.raises(kg.errors.UnknownNodeError, match="did you mean"):  # the service's 404, as the library's error
        g.backend.edit([{"op": "link", "head": "mugg", "task": "chop"}])
    wrong = kg.open(s.spec, token="not-the-token-at-all")
    with pytest.raises(kg.errors.BackendError, match="403"):
        wrong.apply(edit.add_task(wrong.data(), "whittle"))
    anonymous = kg.open(s.spec)
    with pytest.raises(kg.errors.BackendError, match="401"):
        anonymous.apply(edit.add_task(anonymous.data(), "whittle"))
