"""``both``: one logistic model over the embedding and WordNet features together (calibrated)."""
from __future__ import annotations

import numpy as np

from kg.generators.base import FeatureGenerator
from kg.generators.embedding import EmbeddingGenerator
from kg.generators.wordnet_transfer import WordNetTransferGenerator


class CombinedGenerator(FeatureGenerator):
    name = "both"

    def __init__(self):
        self.parts = (EmbeddingGenerator(), WordNetTransferGenerator())

    def feature_names(self, mode):
        return [f"{p.name}.{n}" for p in self.parts for n in p.feature_names(mode)]

    def features(self, data, heads, tasks, mode):
        return np.concatenate([p.features(data, heads, tasks, mode) for p in self.parts], axis=-1)
