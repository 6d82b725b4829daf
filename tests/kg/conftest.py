"""Fixtures of the knowledge-layer tests: every backend, filled with the shipped ontology."""
from __future__ import annotations

import pytest

import kg
from kg.cache import read_ontology
from ontologies import SHIPPED
from tests.helpers import OxigraphServer

BACKENDS = ["networkx", "rdflib", "oxigraph", "sparql"]


@pytest.fixture(scope="session")
def oxigraph_server(tmp_path_factory):
    server = OxigraphServer(tmp_path_factory.mktemp("oxigraph-server"))
    yield server
    server.stop()


@pytest.fixture(scope="session")
def shipped():
    return read_ontology(SHIPPED)


@pytest.fixture(params=BACKENDS)
def spec(request, tmp_path):
    """A spec string naming an empty store of each backend."""
    name = request.param
    if name == "networkx":
        return str(tmp_path / "kg.ttl")
    if name == "rdflib":
        return f"rdflib:{tmp_path / 'kg.trig'}"
    if name == "oxigraph":
        return f"oxigraph:{tmp_path / 'store'}"
    server = request.getfixturevalue("oxigraph_server")
    server.clear()
    return server.url


@pytest.fixture
def filled(spec, shipped):
    """(spec, KnowledgeGraph) with the shipped ontology stored in the backend."""
    g = kg.open(spec, create=True)
    g.replace(shipped)
    yield spec, g
    g.close()
