from __future__ import annotations

import json

import pytest

from kg.generators.import_file import ImportFormatError, read_edges

TSV = "\n".join([
    "head\trelation\ttail\tscore",
    "knife\tUsedFor\tto cut bread\t0.9",
    "mug.n.04\tObjectUse\tdrinking coffee\t0.8",
    "a ladle\tUsedFor\tscoop\t",
    "bowl\tIsA\tcontainer\t0.7",
    "knife\tAtLocation\tkitchen\t0.5",
    "garbage line without tabs",
    "knife\tUsedFor\tto fly to the moon\t0.4",
    "hammer\tUsedFor\tpound\t1.7",
    "cleaver.n.01\tUsedFor\tcut\t0.6",
    "",
    "# a comment",
    "knife\tUsedFor\tcut\t0.95",
    "spatula\tUsedFor\tflip\t0.5",
    "knife\tUsedFor\tcut things\tx",
]) + "\n"


def test_tsv_import(shipped, tmp_path):
    f = tmp_path / "comet.tsv"
    f.write_text(TSV)
    props, bad = read_edges(f, shipped)
    got = {(p.head, p.relation, p.tail): p for p in props}
    assert set(got) == {("knife.n.01", "used_for", "cut"), ("mug.n.04", "used_for", "drink"),
                        ("ladle.n.01", "used_for", "scoop"), ("bowl.n.03", "is_a", "container.n.01")}
    knife = got[("knife.n.01", "used_for", "cut")]
    assert knife.score == 0.95 and knife.evidence == "import:comet.tsv:2,13"  # duplicates merged, best score
    assert got[("ladle.n.01", "used_for", "scoop")].score is None
    reasons = {u.line: u.reason for u in bad}
    assert set(reasons) == {6, 7, 8, 9, 10, 14, 15}  # every other data line is accounted for
    assert "AtLocation" in reasons[6] and "not imported" in reasons[6]
    assert reasons[7].startswith("malformed")
    assert "no task" in reasons[8]
    assert "outside [0, 1]" in reasons[9]
    assert "add-class cleaver.n.01" in reasons[10]
    assert "ambiguous" in reasons[14] and "spatula.n.01" in reasons[14]
    assert "not a number" in reasons[15]
    assert all("\n" not in u.reason for u in bad)


def test_jsonl_import_with_generations(shipped, tmp_path):
    f = tmp_path / "atomic.jsonl"
    rows = [
        {"head": "rolling pin", "relation": "ObjectUse", "generations": [" to roll dough", " to fly"], "scores": [0.7, 0.2]},
        {"head": "frying pan", "relation": "UsedFor", "tail": "to saute onions", "score": 0.6},
        {"head": "knife", "relation": "CapableOf", "tail": "cut"},
        {"relation": "UsedFor", "tail": "cut"},
    ]
    f.write_text("\n".join(json.dumps(r) for r in rows) + "\n{not json\n")
    props, bad = read_edges(f, shipped)
    assert [(p.head, p.tail, p.score) for p in props] == [("rolling_pin.n.01", "roll", 0.7), ("frying_pan.n.01", "saute", 0.6)]
    assert sorted(u.line for u in bad) == [1, 3, 4, 5]
    assert any("CapableOf" in u.reason for u in bad)
    assert any(u.line == 5 and "malformed JSON" in u.reason for u in bad)


def test_missing_file(shipped, tmp_path):
    with pytest.raises(ImportFormatError, match="no such file"):
        read_edges(tmp_path / "nope.tsv", shipped)


@pytest.mark.parametrize("store", ["ttl", "oxigraph"])
def test_cli_import_and_accept_twice_store_each_edge_once(tmp_path, store):
    """`tog kg import-edges` / `suggest --accept` leave out the edges already in the graph
    (kg.edit.accept(..., existing=data)): a second run adds nothing and keeps the stored scores."""
    from click.testing import CliRunner

    import kg
    from cli.main import cli

    spec = str(tmp_path / "my.ttl") if store == "ttl" else f"oxigraph:{tmp_path / 'store'}"

    def run(*args):
        r = CliRunner().invoke(cli, ["--kg", spec, *args], catch_exceptions=False)
        return r.exit_code, r.output

    assert run("kg", "init")[0] == 0
    f = tmp_path / "comet.tsv"
    f.write_text("knife\tUsedFor\tcut\t0.95\nbowl\tIsA\tcontainer\t0.7\n")
    code, out = run("kg", "import-edges", str(f), "--json")
    assert code == 0 and json.loads(out)["imported"] == 2
    f.write_text("knife\tUsedFor\tcut\t0.10\nladle\tUsedFor\tscoop\t0.6\n")
    code, out = run("kg", "import-edges", str(f), "--json")
    assert code == 0 and json.loads(out)["imported"] == 1  # knife -> cut is already there
    g = kg.open(spec)
    edges = g.data().edges
    assert edges[("knife.n.01", "used_for", "cut", "generated:comet")].score == pytest.approx(0.95)
    assert ("ladle.n.01", "used_for", "scoop", "generated:comet") in edges
    if store == "oxigraph":  # the stored annotation has one score (re-adding the edge would add a second)
        from kg import vocab as V

        iri = V.edge_iri("knife.n.01", "used_for", "cut", "generated:comet")
        res = g.sparql(f"SELECT ?s WHERE {{ GRAPH ?g {{ <{iri}> <{V.P_SCORE}> ?s }} }}")
        assert [float(r[0].toPython()) for r in res.rows] == [pytest.approx(0.95)]
    g.close()
