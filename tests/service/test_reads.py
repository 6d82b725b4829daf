"""Read routes of a real `tog serve` over the shipped ontology: answers equal the library's, errors are JSON."""
from __future__ import annotations

import io
import json
import re
import urllib.parse

import numpy as np
import pytest

import kg
from kg.errors import UnknownNodeError

MUG_TASKS = ["drink", "handover", "pour", "scoop"]


@pytest.fixture(scope="module")
def local():
    return kg.open()


def test_healthz_names_backend_version_and_uptime(shipped_server, local):
    from kg import graph_version

    status, headers, body = shipped_server.request("GET", "/healthz")
    doc = json.loads(body)
    assert status == 200 and doc["status"] == "ok"
    assert doc["backend"] == local.backend.describe()
    assert doc["version"] == graph_version.version(local.data()) and headers["etag"] == f'"{doc["version"]}"'
    assert doc["uptime_s"] >= 0 and doc["writable"] is False
    assert (doc["nodes"], doc["edges"]) == (len(local.data().nodes), len(local.data().edges))


def test_affords_body_and_explain(shipped_server, local):
    status, doc = shipped_server.get_json("/v1/affords/mug")
    assert status == 200 and doc["node"] == "mug.n.04"
    assert [t["task"] for t in doc["tasks"]] == MUG_TASKS
    assert all(set(t) == {"task", "label", "score", "direct"} for t in doc["tasks"])
    status, doc = shipped_server.get_json("/v1/affords/vessel.n.03?explain=1")
    expected = [a.to_json() for a in local.affords("vessel.n.03")]
    assert status == 200 and doc["tasks"] == json.loads(json.dumps(expected))
    assert doc["tasks"][0]["evidence"][0]["path"][0] == "vessel.n.03"
    status, doc = shipped_server.get_json("/v1/affords/vessel.n.03?variant=tasks+wordnet")
    assert status == 200 and doc["variant"] == "tasks+wordnet"


def test_used_for_show_hierarchy_neighbours_stats(shipped_server, local):
    status, doc = shipped_server.get_json("/v1/used-for/pick%20up")
    assert status == 200 and doc["task"] == "pick_up"
    assert {c["class"] for c in doc["classes"]} == {e.head for e in local.used_for("pick_up")}
    assert shipped_server.get_json("/v1/nodes/mug")[1] == local.show("mug")
    assert shipped_server.get_json("/v1/nodes/mug.n.04/ancestors")[1] == {
        "node": "mug.n.04", "ancestors": ["container.n.01", "entity.n.01", "instrumentality.n.03", "vessel.n.03"]}
    assert "sifter.n.01" in shipped_server.get_json("/v1/nodes/strainer.n.01/descendants")[1]["descendants"]
    status, doc = shipped_server.get_json("/v1/nodes/pour/neighbours")
    assert status == 200 and doc["edges"] == json.loads(json.dumps(local.neighbours("pour")))
    for variant, sizes in (("tasks", (131, 693)), ("wordnet", (155, 106)), ("tasks+wordnet", (155, 799))):
        status, doc = shipped_server.get_json("/v1/stats?variant=" + urllib.parse.quote(variant))
        assert status == 200 and (doc["nodes"], doc["edges"]) == sizes


def test_suggest_with_the_wordnet_generator(shipped_server, local):
    from kg import generators

    status, doc = shipped_server.get_json("/v1/suggest/vessel.n.03?method=wordnet&top_k=3")
    expected = generators.get("wordnet").propose(local.data(), head="vessel.n.03", top_k=3)
    assert status == 200 and doc["class"] == "vessel.n.03"
    assert [(p["tail"], p["score"]) for p in doc["proposals"]] == [(p.tail, round(float(p.score), 4)) for p in expected]


def test_adjacency_as_json_and_npz(shipped_server, local):
    ref = local.adjacency("tasks+wordnet")
    status, doc = shipped_server.get_json("/v1/adjacency")
    assert status == 200 and doc["digest"] == ref.digest and doc["names"] == list(ref.names)
    assert np.array_equal(np.array(doc["edge_index"]), ref.edge_index)
    status, headers, body = shipped_server.request("GET", "/v1/adjacency?variant=tasks",
                                                   headers={"Accept": "application/x-npz"})
    assert status == 200 and headers["content-type"] == "application/x-npz"
    arrays = np.load(io.BytesIO(body), allow_pickle=False)
    tasks = local.adjacency("tasks")
    assert str(arrays["digest"]) == tasks.digest and arrays["edge_index"].shape == (2, 693)
    assert np.array_equal(arrays["edge_type"], tasks.edge_type)


def test_etag_and_if_none_match(shipped_server):
    version = shipped_server.version()
    status, headers, _ = shipped_server.request("GET", "/v1/affords/mug.n.04")
    assert status == 200 and headers["etag"] == f'"{version}"'
    status, headers, body = shipped_server.request("GET", "/v1/affords/mug.n.04", headers={"If-None-Match": f'"{version}"'})
    assert status == 304 and body == b""
    status, _, _ = shipped_server.request("GET", "/v1/affords/mug.n.04", headers={"If-None-Match": '"older"'})
    assert status == 200


def test_unknown_node_is_404_with_the_cli_suggestions(shipped_server, local):
    with pytest.raises(UnknownNodeError) as err:
        local.affords("mugg")
    for _ in range(2):  # computed, then from the cache: the same answer
        status, headers, body = shipped_server.request("GET", "/v1/affords/mugg")
        doc = json.loads(body)
        assert status == 404 and headers["content-type"] == "application/json"
        assert doc["error"] == str(err.value) and doc["suggestions"] == err.value.suggestions == ["mug.n.04"]


@pytest.mark.parametrize("path, status, words", [
    ("/v1/nodes/spatula", 400, "ambiguous"),
    ("/v1/affords/mug?variant=everything", 400, "unknown graph variant"),
    ("/v1/affords/mug?min_score=2", 422, "min_score"),
    ("/v1/suggest/mug?method=oracle", 422, "method"),
    ("/v1/used-for/teleport", 404, "unknown task"),
    ("/v1/nowhere", 404, "no route"),
])
def test_bad_reads_answer_json_errors(shipped_server, path, status, words):
    got, headers, body = shipped_server.request("GET", path)
    doc = json.loads(body)
    assert got == status and headers["content-type"] == "application/json"
    assert set(doc) >= {"error"} and words in doc["error"] and "Traceback" not in doc["error"]


def test_wrong_method_is_a_json_405(shipped_server):
    status, _, body = shipped_server.request("DELETE", "/v1/affords/mug")
    assert status == 405 and "not allowed" in json.loads(body)["error"]


def test_openapi_and_offline_docs(shipped_server):
    status, doc = shipped_server.get_json("/openapi.json")
    assert status == 200
    for path in ("/healthz", "/v1/stats", "/v1/affords/{node}", "/v1/used-for/{task}", "/v1/nodes/{name}",
                 "/v1/suggest/{cls}", "/v1/adjacency", "/v1/sparql", "/v1/edits", "/v1/grasps"):
        assert path in doc["paths"], path
    assert "EditOps" in doc["components"]["schemas"] and "Link" in doc["components"]["schemas"]
    for page in ("/docs", "/redoc"):
        status, headers, body = shipped_server.request("GET", page)
        html = body.decode()
        assert status == 200 and headers["content-type"].startswith("text/html")
        external = re.findall(r"""(?:src|href|url)\s*[=:(]\s*['"]?(https?://[^'")\s>]+)""", html)
        assert external == [], external  # no CDN: the page works without internet access
        assert "http://" not in html and "https://" not in html
        for asset in re.findall(r"""(?:src|href)=["'](/[^"']+)["']""", html):
            assert shipped_server.request("GET", asset)[0] == 200, asset


def test_records_and_edges_for_clients(shipped_server, local):
    status, doc = shipped_server.get_json("/v1/graph")
    assert status == 200 and len(doc["nodes"]) == 155 and len(doc["edges"]) == 799
    status, doc = shipped_server.get_json("/v1/edges?head=mug.n.04&relation=used_for")
    assert [e["tail"] for e in doc["edges"]] == MUG_TASKS


def test_the_client_backend_reads_like_the_library(shipped_server, local):
    g = kg.open(shipped_server.spec)
    assert g.backend.describe() == shipped_server.spec and "tog+http" in kg.backends.available()
    assert [a.task for a in g.affords("mug")] == MUG_TASKS
    assert g.data().nodes == local.data().nodes and g.data().edges == local.data().edges
    assert g.adjacency("tasks+wordnet").digest == local.adjacency("tasks+wordnet").digest
    with pytest.raises(kg.errors.ReadOnlyError):  # the service has no token: it is read-only
        g.apply(kg.edit.add_task(g.data(), "chop"))
    g.close()


def test_cli_runs_against_the_service(shipped_server):
    import subprocess
    import sys

    from tests.service.helpers import ROOT

    r = subprocess.run([sys.executable, "-m", "cli.main", "--kg", shipped_server.spec, "kg", "affords", "mug"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "drink, handover, pour, scoop"
