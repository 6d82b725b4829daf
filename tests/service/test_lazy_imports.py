"""A KG-only deployment never imports torch (nor open3d, nor the sentence model), whatever KG route it answers."""
from __future__ import annotations

import sys
import urllib.parse

import numpy as np

import kg
from kg import edit
from tests.service.helpers import TogServer

HEAVY = ("torch", "open3d", "sentence_transformers")
# runs `tog ...` and, when the process ends, prints which heavy modules it had imported
LAUNCHER = [sys.executable, "-c",
            "import atexit, sys\n"
            f"atexit.register(lambda: print('HEAVY-IMPORTED', sorted(m for m in {HEAVY!r} if m in sys.modules), flush=True))\n"
            "from cli.main import main\n"
            "main(sys.argv[1:])\n"]


def test_kg_routes_never_import_torch(tmp_path, store):
    s = TogServer(store, token_dir=tmp_path, launcher=LAUNCHER)
    try:
        for path in ("/healthz", "/v1/stats?variant=tasks", "/v1/affords/vessel.n.03?explain=1", "/v1/used-for/pour",
                     "/v1/nodes/mug", "/v1/nodes/mug/ancestors", "/v1/nodes/container.n.01/descendants",
                     "/v1/nodes/pour/neighbours", "/v1/suggest/vessel.n.03?method=wordnet", "/v1/adjacency",
                     "/v1/graph", "/v1/edges?tail=pour", "/openapi.json", "/docs", "/v1/affords/mugg",
                     "/v1/sparql?" + urllib.parse.urlencode({"query": "ASK { GRAPH ?g { ?s ?p ?o } }"})):
            status, _, _ = s.request("GET", path)
            assert status in (200, 404), path
        assert s.request("GET", "/v1/adjacency", headers={"Accept": "application/x-npz"})[0] == 200
        status, doc, _ = s.edit([{"op": "add-class", "synset": "cleaver"}, {"op": "add-task", "task": "chop", "like": "cut"},
                                 {"op": "import-edges", "rows": [["cleaver", "UsedFor", "chop", 0.9]]}])
        assert status == 200, doc
        g = kg.open(s.spec, token=s.token)
        g.apply(edit.link(g.data(), "mug.n.04", "chop"))
        assert np.asarray(g.adjacency().edge_index).shape[0] == 2
    finally:
        s.stop()
    line = [ln for ln in s.lines if ln.startswith("HEAVY-IMPORTED")]
    assert line == ["HEAVY-IMPORTED []\n"], s.output()[-2000:]


def test_the_check_sees_an_import_of_torch(tmp_path):
    """The launcher does report torch when a route loads it (so the test above can fail)."""
    s = TogServer(None, launcher=LAUNCHER)
    try:
        status, _, body = s.request("GET", "/v1/suggest/vessel.n.03?method=embedding&top_k=2", timeout=300)
        assert status == 200, body
    finally:
        s.stop()
    assert any(ln.startswith("HEAVY-IMPORTED") and "torch" in ln for ln in s.lines), s.output()[-2000:]
