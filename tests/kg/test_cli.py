"""The `tog kg` commands end to end, as a user runs them."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from cli.main import cli
from tests.helpers import free_port, write_misc_pkl

TOG = [sys.executable, "-m", "cli.main"]


def run(*args, env=None):
    r = CliRunner().invoke(cli, list(args), env=env, catch_exceptions=False)
    return r.exit_code, r.output


def test_stats_json_shape():
    code, out = run("kg", "stats", "--variant", "tasks", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["nodes"] == 131 and doc["edges"] == 693
    assert set(doc) == {"variant", "min_score", "nodes", "edges", "nodes_by_type", "edges_by_relation",
                        "edges_by_source", "backend"}


def test_affords_used_for_show():
    assert run("kg", "affords", "mug.n.04") == (0, "drink, handover, pour, scoop\n")
    code, out = run("kg", "affords", "mug.n.04", "--explain")
    assert code == 0 and "mug.n.04 -used_for-> pour  [stage1]" in out
    code, out = run("kg", "affords", "vessel.n.03", "--explain")
    assert code == 0 and "via vessel.n.03 ->" in out
    code, out = run("kg", "used-for", "scoop")
    assert code == 0 and "mug.n.04" in out.split()
    code, out = run("kg", "show", "container.n.01", "--json")
    assert code == 0 and json.loads(out)["type"] == "concept"
    code, out = run("kg", "affords", "mug", "--json")
    assert json.loads(out)["node"] == "mug.n.04"


def test_stats_with_instances(tmp_path):
    from kg.cache import read_ontology
    from ontologies import SHIPPED

    counts = {n: x.instance_count for n, x in read_ontology(SHIPPED).nodes.items() if x.type == "class"}
    root = write_misc_pkl(tmp_path, counts)
    code, out = run("kg", "stats", "--variant", "tasks+wordnet", "--instances", str(root), "--json")
    doc = json.loads(out)
    assert code == 0 and (doc["nodes"], doc["edges"]) == (345, 989)


@pytest.mark.parametrize("fmt", ["ttl", "nt", "jsonld", "graphml", "json", "trig", "nq"])
def test_export_formats(tmp_path, fmt):
    out = tmp_path / f"g.{fmt}"
    code, _ = run("kg", "export", "--format", fmt, "-o", str(out))
    assert code == 0 and out.stat().st_size > 10000
    if fmt == "json":
        doc = json.loads(out.read_text())
        assert doc["format"] == "tog-kg/1" and len(doc["edges"]) == 799
    if fmt == "graphml":
        import networkx as nx

        g = nx.read_graphml(out)
        assert g.number_of_nodes() == 155 and g.number_of_edges() == 799


def test_init_then_query_a_persistent_store(tmp_path):
    store = f"oxigraph:{tmp_path / 'kgstore'}"
    code, out = run("--kg", store, "kg", "init")
    assert code == 0 and "155 nodes" in out
    code, out = run("--kg", store, "kg", "init")
    assert code == 1 and "already holds a graph" in out
    assert run("--kg", store, "kg", "affords", "mug.n.04")[1] == "drink, handover, pour, scoop\n"
    code, out = run("--kg", store, "kg", "sparql",
                    "SELECT (COUNT(*) AS ?n) WHERE { GRAPH ?g { ?c <https://w3id.org/tog/vocab#usedFor> ?t } }")
    assert code == 0 and out.split() == ["n", "693"]
    # a .ttl copy, through TOG_KG
    f = tmp_path / "my.ttl"
    assert run("--kg", str(f), "kg", "init")[0] == 0
    code, out = run("kg", "stats", "--json", env={"TOG_KG": str(f)})
    assert json.loads(out)["backend"] == f"networkx:{f}"


def _tog(*args, env_extra=None):
    env = dict(os.environ, **(env_extra or {}))
    return subprocess.run(TOG + list(args), capture_output=True, text=True, env=env, cwd=Path(__file__).parents[2])


def test_errors_are_one_line_without_traceback(tmp_path):
    bad = tmp_path / "bad.ttl"
    bad.write_text("this is not turtle", encoding="utf-8")
    port = free_port()  # nothing listens there
    cases = [
        (["--kg", str(bad), "kg", "stats"], "not a valid turtle file"),
        (["--kg", f"http://127.0.0.1:{port}", "kg", "stats"], "cannot reach SPARQL endpoint"),
        (["kg", "affords", "mugg"], "did you mean: mug.n.04"),
        (["kg", "show", "spatula"], "ambiguous"),
        (["--kg", "nosuch:thing", "kg", "stats"], "unknown knowledge-graph spec"),
        (["--kg", f"oxigraph:{tmp_path / 'none'}", "kg", "stats"], "no Oxigraph store"),
        (["kg", "stats", "--variant", "tasks+colours"], "unknown graph variant"),
        (["kg", "init"], "name the store to initialise"),
    ]
    for args, expected in cases:
        r = _tog(*args)
        assert r.returncode != 0, args
        assert expected in r.stderr, (args, r.stderr)
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_locked_store_is_one_clear_line(tmp_path):
    store = tmp_path / "kgstore"
    assert _tog("--kg", f"oxigraph:{store}", "kg", "init").returncode == 0
    holder = subprocess.Popen(
        [sys.executable, "-c", f"import pyoxigraph, sys; s = pyoxigraph.Store({str(store)!r}); print('ok', flush=True); sys.stdin.read()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,  # holds the store until killed
    )
    try:
        assert holder.stdout.readline().strip() == "ok"
        r = _tog("--kg", f"oxigraph:{store}", "kg", "stats")
        assert r.returncode == 1 and "in use by another process" in r.stderr and "Traceback" not in r.stderr
    finally:
        holder.kill()
        holder.wait()
    # the store is intact afterwards
    r = _tog("--kg", f"oxigraph:{store}", "kg", "stats", "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["edges"] == 799


def test_query_commands_do_not_import_torch_or_open3d():
    code = (
        "import sys; from cli.main import main\n"
        "try:\n    main(['kg', 'affords', 'mug.n.04'])\nexcept SystemExit:\n    pass\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('torch', 'open3d', 'sentence_transformers'))\n"
        "print('HEAVY', heavy)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=Path(__file__).parents[2])
    assert "drink, handover, pour, scoop" in r.stdout
    assert "HEAVY []" in r.stdout, r.stdout


def test_affords_answers_from_the_compiled_cache_without_rdflib_or_networkx():
    """A cold `tog kg affords` on the shipped graph reads the records cache with the stdlib only;
    so do the other query commands."""
    from kg.cache import cache_file
    from ontologies import SHIPPED

    queries = [["kg", "affords", "mug.n.04"], ["kg", "affords", "vessel.n.03", "--explain"], ["kg", "used-for", "scoop"],
               ["kg", "show", "mug"], ["kg", "ancestors", "mug.n.04"], ["kg", "descendants", "container.n.01"],
               ["kg", "neighbours", "mug.n.04"], ["kg", "stats", "--json"]]
    heavy = "sorted({m.split('.')[0] for m in sys.modules} & {'rdflib', 'networkx', 'torch', 'open3d', " \
            "'sentence_transformers', 'pyoxigraph', 'sklearn'})"
    code = ("import sys; from cli.main import main\n"
            "def run(args):\n    try:\n        main(args)\n    except SystemExit as e:\n        assert not e.code, (args, e.code)\n"
            f"run({queries[0]!r})\nprint('HEAVY', {heavy}, flush=True)\n"
            f"for q in {queries[1:]!r}:\n    run(q)\nprint('HEAVY', {heavy})\n")
    runs = []
    for _ in range(2):  # the first run may parse the Turtle (and fill the cache), the second must not
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=Path(__file__).parents[2])
        assert r.returncode == 0 and "drink, handover, pour, scoop" in r.stdout, r.stdout + r.stderr
        runs.append(r.stdout)
    assert cache_file(SHIPPED).is_file()
    assert runs[1].count("HEAVY []") == 2, runs[1]
    assert "via vessel.n.03 ->" in runs[1] and "instrumentality.n.03" in runs[1]
