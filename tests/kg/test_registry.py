"""Backend registry: built-in names, spec parsing, third-party backends through entry points."""
from __future__ import annotations

import sys

import pytest

import kg
from kg.backends import registry
from kg.backends.networkx_backend import NetworkxBackend
from kg.errors import UnknownBackendError


def test_spec_parsing():
    assert registry.parse_spec(None) == ("networkx", None)
    assert registry.parse_spec("my.ttl") == ("networkx", "my.ttl")
    assert registry.parse_spec("rdflib") == ("rdflib", None)
    assert registry.parse_spec("oxigraph:kgstore") == ("oxigraph", "kgstore")
    assert registry.parse_spec("http://127.0.0.1:7878") == ("sparql", "http://127.0.0.1:7878")
    with pytest.raises(UnknownBackendError):
        registry.parse_spec("bogus:1")


def test_endpoint_layouts():
    from kg.backends.sparql_backend import endpoint_urls

    assert endpoint_urls("http://h:7878") == ("http://h:7878/query", "http://h:7878/update")
    assert endpoint_urls("http://h:3030/ds") == ("http://h:3030/ds", "http://h:3030/ds")
    assert endpoint_urls("http://h:3030/ds/sparql", "http://h:3030/ds/update") == (
        "http://h:3030/ds/sparql", "http://h:3030/ds/update")


def test_query_commands_never_import_the_rdf_store_modules():
    import subprocess

    code = ("import sys, kg; g = kg.open(); g.affords('mug.n.04');"
            "print(sorted(m for m in sys.modules if m.startswith(('pyoxigraph', 'kg.backends.oxigraph', 'kg.backends.sparql'))))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.strip() == "[]", r.stdout + r.stderr


class Recording(NetworkxBackend):
    name = "recording"


def test_third_party_backend_through_an_entry_point(tmp_path, monkeypatch):
    dist = tmp_path / "tog_plugin-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: tog-plugin\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[tog.kg_backends]\nrecording = tests.kg.test_registry:Recording\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert "recording" in registry.available()
    g = kg.open(f"recording:{tmp_path / 'x.ttl'}")
    assert type(g.backend).__name__ == "Recording"
    g.replace(kg.open().data())
    assert g.stats("tasks")["edges"] == 693


def test_register_at_run_time(tmp_path):
    registry.register("mine", Recording)
    try:
        assert isinstance(kg.open("mine").backend, Recording)
    finally:
        registry._extra.pop("mine")
