"""Fixtures of the model tests."""
from __future__ import annotations

import pytest
import torch

from model_helpers import make_adjacency

@pytest.fixture
def adj() -> Adjacency:
    return make_adjacency()


@pytest.fixture
def emb(adj) -> torch.Tensor:
    g = torch.Generator().manual_seed(0)
    return torch.randn(adj.num_nodes, 12, generator=g)


@pytest.fixture(autouse=True)
def _one_thread():
    """Tiny models gain nothing from 2 OpenMP threads, and on a shared 2-core machine a busy
    neighbour makes 2-thread regions spin (seen: 1.4 s instead of 35 ms per training step)."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)
