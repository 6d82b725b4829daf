"""Fixtures of the knowledge-layer tests: every backend, filled with the shipped ontology."""
from __future__ import annotations

import pytest

import kg
from kg.cache import read_ontology
from ontologies import SHIPPED
from tests.helpers import OxigraphServer

BACKENDS = ["networkx", "rdflib", "oxigraph", "sparql", "service"]


@pytest.fixture(scope="session")
def oxigraph_server(tmp_path_factory):
    server = OxigraphServer(tmp_path_factory.mktemp("oxigraph-server"))
    yield server
    server.stop()


@pytest.fixture(scope="session")
def tog_service(tmp_path_factory):
    from tests.service.helpers import service_over_empty_store

    server = service_over_empty_store(tmp_path_factory.mktemp("tog-service"))
    yield server
    server.stop()


@pytest.fixture
def tog_service_spec(tog_service, monkeypatch):
    """The service's client spec, its store emptied, its token in TOG_TOKEN for every kg.open."""
    monkeypatch.setenv("TOG_TOKEN", tog_service.token)
    tog_service.clear()
    return tog_service.spec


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
    if name == "service":  # a real `tog serve` over an Oxigraph store (tests/service/helpers.py)
        return request.getfixturevalue("tog_service_spec")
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
