"""Fixtures of the ontology-editing tests: real WordNet provisioned into a temporary folder."""
from __future__ import annotations

import os

import pytest

from kg.cache import read_ontology
from ontologies import SHIPPED


@pytest.fixture(scope="session", autouse=True)
def wordnet_data(tmp_path_factory):
    """WordNet 3.0 installed by kg.wordnet.install() into a fresh TOG_NLTK_DATA (machine state unused)."""
    from kg import wordnet

    old = os.environ.get("TOG_NLTK_DATA")
    d = tmp_path_factory.mktemp("nltk")
    os.environ["TOG_NLTK_DATA"] = str(d)
    root = wordnet.install()
    yield root
    if old is None:
        os.environ.pop("TOG_NLTK_DATA", None)
    else:
        os.environ["TOG_NLTK_DATA"] = old


@pytest.fixture(scope="session")
def shipped():
    return read_ontology(SHIPPED)
