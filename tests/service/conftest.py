"""Fixtures of the service tests: real `tog serve` processes on 127.0.0.1, stopped after each test."""
from __future__ import annotations

import pytest

from tests.service.helpers import TogServer, init_store


@pytest.fixture
def start(request):
    """``start(spec, *args, token=True)`` -> a running :class:`TogServer` (stopped at teardown)."""
    servers = []

    def _start(spec, *args, token: bool = True, env: dict | None = None, tmp=None):
        tmp = tmp or request.getfixturevalue("tmp_path")
        server = TogServer(spec, *args, token_dir=tmp if token else None, env=env)
        servers.append(server)
        return server

    yield _start
    for s in servers:
        s.stop()


@pytest.fixture
def store(tmp_path) -> str:
    """An Oxigraph store holding the shipped ontology: its spec."""
    spec = f"oxigraph:{tmp_path / 'store'}"
    init_store(spec)
    return spec


@pytest.fixture(scope="module")
def shipped_server(tmp_path_factory):
    """A read-only service over the shipped ontology (no --kg, no token), shared by a module's tests."""
    server = TogServer(None)
    yield server
    server.stop()
