"""``embedding``: Used-For scores from the shipped sentence-embedding model (all-MiniLM-L6-v2).

Texts: a class or concept is ``"<label>: <gloss>"`` (gloss from the node, else from WordNet when it
is installed, else the label alone); a task is ``"used to <verb>"``. Features (see
:class:`~kg.generators.base.FeatureGenerator`): the cosine of class and task texts, and votes of
the classes (or tasks) whose texts are nearest. The model and its on-disk text cache are
:mod:`kg.sentence_model`'s: torch is imported only when a text is not in the cache.
"""
from __future__ import annotations

import numpy as np

from kg.adjacency import node_text
from kg.errors import TogError
from kg.generators.base import FeatureGenerator
from kg.records import KGData, Node
from kg.sentence_model import DIM, MODEL_ID, EmbeddingModelError, TextEmbedder, embedder

__all__ = ["EmbeddingGenerator", "TextEmbedder", "embedder", "EmbeddingModelError", "MODEL_ID",
           "class_text", "task_text", "node_gloss"]


def node_gloss(node: Node) -> str | None:
    if node.gloss:
        return node.gloss
    if ".n." in node.name:
        try:
            from kg import wordnet

            return wordnet.gloss(node.name)
        except TogError:
            return None
    return None


def class_text(node: Node) -> str:
    return node_text(node.label, node_gloss(node))  # "<label>: <gloss>", as the grasp models embed it


def task_text(node: Node) -> str:
    return f"used to {node.label}"


class EmbeddingGenerator(FeatureGenerator):
    name = "embedding"

    def __init__(self):
        self._vec: dict[str, np.ndarray] = {}

    def _vectors(self, data: KGData, names: list[str]) -> np.ndarray:
        texts = {}
        for n in names:
            node = data.nodes[n]
            texts[n] = task_text(node) if node.type == "task" else class_text(node)
        todo = [n for n in names if (n, texts[n]) not in self._vec]
        if todo:
            vecs = embedder().embed([texts[n] for n in todo])
            for n, v in zip(todo, vecs):
                self._vec[(n, texts[n])] = v
        return np.stack([self._vec[(n, texts[n])] for n in names]) if names else np.zeros((0, DIM))

    def pair_similarity(self, data, heads, tasks):
        return self._vectors(data, heads) @ self._vectors(data, tasks).T

    def class_similarity(self, data, a, b):
        return self._vectors(data, a) @ self._vectors(data, b).T

    def task_similarity(self, data, a, b):
        return self._vectors(data, a) @ self._vectors(data, b).T

    def explain(self, data, head, task, feats, mode):
        base = super().explain(data, head, task, feats, mode)
        return f"'{class_text(data.nodes[head])[:60]}' vs '{task_text(data.nodes[task])}': {base}"
