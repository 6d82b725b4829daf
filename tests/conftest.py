"""Shared fixtures: an isolated cache folder for every test session."""
from __future__ import annotations

import os

import pytest


@pytest.fixture(autouse=True, scope="session")
def _isolated_cache(tmp_path_factory):
    os.environ["TOG_CACHE_DIR"] = str(tmp_path_factory.mktemp("tog-cache"))
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    yield
