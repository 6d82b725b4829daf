"""Tokens, read-only mode, bind refusal, no token in logs, SPARQL updates refused (and never executed)."""
from __future__ import annotations

import json
import subprocess
import sys
import urllib.parse

import pytest

import kg
from kg import graph_version
from tests.service.helpers import ROOT, TogServer

LINK = [{"op": "link", "head": "mug", "task": "stir"}]


def test_writes_need_the_right_token(start, store):
    s = start(store, "--access-log")
    status, doc, headers = s.edit(LINK, token=False)
    assert status == 401 and headers["www-authenticate"].startswith("Bearer") and doc["type"] == "AuthError"
    status, _, raw = s.request("POST", "/v1/edits", json.dumps(LINK), headers={"Authorization": f"Basic {s.token}"})
    assert status == 401
    wrong = s.token[:-1] + ("x" if s.token[-1] != "x" else "y")
    assert s.edit(LINK, token=wrong)[0] == 403
    assert s.edit(LINK, token=wrong + "longer")[0] == 403
    assert s.get_json("/v1/affords/mug")[0] == 200  # reads need no token
    status, doc, _ = s.edit(LINK)
    assert status == 200 and doc["ops"][0]["added_edges"] == [["mug.n.04", "used_for", "stir", "user"]]
    # a bad token never reaches the body: an unauthenticated malformed body is still 401
    assert s.request("POST", "/v1/edits", b"{not json", headers={"Content-Type": "application/json"})[0] == 401
    s.stop()
    log = s.output()
    assert "POST /v1/edits" in log  # the access log was on
    assert s.token not in log and wrong not in log  # no token ever appears in a log


def test_without_a_token_file_the_service_is_read_only(start, store):
    s = start(store, token=False)
    before = s.version()
    status, doc, _ = s.edit(LINK, token="anything-at-all-here")
    assert status == 403 and "read-only" in doc["error"] and "--token-file" in doc["error"]
    assert s.get_json("/healthz")[1]["writable"] is False and s.version() == before


def _serve(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cli.main", "serve", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)


def test_binding_beyond_loopback_without_a_token_is_refused():
    r = _serve("--host", "0.0.0.0", "--port", "0")
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "refusing to listen on 0.0.0.0 without --token-file" in lines[0]
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("content, words", [(None, "cannot read the token file"), ("short", "too short"),
                                            ("", "empty"), ("has a space in it ok", "printable")])
def test_bad_token_files_fail_in_one_line(tmp_path, content, words):
    f = tmp_path / "token"
    if content is not None:
        f.write_text(content)
    r = _serve("--token-file", str(f), "--port", "0")
    assert r.returncode != 0 and words in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_a_token_file_readable_by_others_is_warned_about(tmp_path, store):
    f = tmp_path / "token"
    f.write_text("a" * 32)
    f.chmod(0o644)
    s = TogServer(store, "--token-file", str(f))
    try:
        assert "readable by other users" in s.output()
        assert "a" * 32 not in s.output()
    finally:
        s.stop()


UPDATES = [
    ("form update=", "POST", {"update": "INSERT DATA { GRAPH <https://w3id.org/tog/source/x> { <urn:a> <urn:b> <urn:c> } }"},
     "application/x-www-form-urlencoded"),
    ("sparql-update body", "POST", "DROP ALL", "application/sparql-update"),
    ("query= holding an update", "POST", {"query": "PREFIX x: <urn:x#>\n# comment\nDELETE WHERE { GRAPH ?g { ?s ?p ?o } }"},
     "application/x-www-form-urlencoded"),
    ("GET ?query=CLEAR", "GET", {"query": "CLEAR ALL"}, None),
    ("sparql-query body holding an update", "POST", "base <urn:x> INSERT DATA { <urn:a> <urn:b> <urn:c> }",
     "application/sparql-query"),
]


def test_sparql_updates_are_refused_and_never_executed(start, store):
    s = start(store)
    before = s.version()
    for label, method, body, ctype in UPDATES:
        if method == "GET":
            status, _, raw = s.request("GET", "/v1/sparql?" + urllib.parse.urlencode(body))
        else:
            data = urllib.parse.urlencode(body) if isinstance(body, dict) else body
            status, _, raw = s.request("POST", "/v1/sparql", data, headers={"Content-Type": ctype}, token=True)
        assert status == 403, (label, raw)
        assert "updates are not accepted" in json.loads(raw)["error"], label
    assert s.version() == before
    s.stop()
    g = kg.open(store)
    assert graph_version.version(g.data()) == before
    assert not g.sparql("ASK { GRAPH ?g { <urn:a> <urn:b> <urn:c> } }").value
    g.close()


def test_sparql_queries_over_the_protocol(start, store):
    s = start(store)
    q = ("SELECT ?t WHERE { GRAPH ?g { <https://w3id.org/tog/synset/mug.n.04> "
         "<https://w3id.org/tog/vocab#usedFor> ?t } } ORDER BY ?t")
    status, headers, raw = s.request("GET", "/v1/sparql?" + urllib.parse.urlencode({"query": q}))
    assert status == 200 and headers["content-type"].startswith("application/sparql-results+json")
    got = [b["t"]["value"].rsplit("/", 1)[1] for b in json.loads(raw)["results"]["bindings"]]
    assert got == ["drink", "handover", "pour", "scoop"]
    status, _, raw = s.request("POST", "/v1/sparql", "ASK { GRAPH ?g { ?s ?p ?o } }",
                               headers={"Content-Type": "application/sparql-query"})
    assert status == 200 and json.loads(raw)["boolean"] is True
    construct = ("CONSTRUCT { <https://w3id.org/tog/synset/mug.n.04> <urn:does> ?t } WHERE { GRAPH ?g { "
                 "<https://w3id.org/tog/synset/mug.n.04> <https://w3id.org/tog/vocab#usedFor> ?t } }")
    status, headers, raw = s.request("POST", "/v1/sparql", urllib.parse.urlencode({"query": construct}),
                                     headers={"Content-Type": "application/x-www-form-urlencoded"})
    assert status == 200 and headers["content-type"].startswith("application/n-triples")
    assert raw.decode().count(" .\n") == 4
    for query, code in (("SELECT ?x WHERE { ?x", 400), ("DESCRIBE <urn:x>", 400), ("", 400)):
        status, _, raw = s.request("GET", "/v1/sparql?" + urllib.parse.urlencode({"query": query}))
        assert status == code and json.loads(raw)["error"], query
