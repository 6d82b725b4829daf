"""Graph variants for ablations: which node types and edges a view of the graph keeps.

A variant is ``+``-joined tokens:

``tasks``      Used-For edges (curated: Stage 1 and user edits)
``wordnet``    the hypernym concepts and Is-A edges (curated: WordNet and user edits)
``generated``  edges proposed by generators, kept when ``score >= min_score``
``instances``  object-instance nodes and their instance-of edges

Object classes and tasks are always present (so ``wordnet`` keeps the tasks as isolated
nodes, as in the paper's ablation). An edge is kept only when both its ends are.
The paper's sizes: ``tasks`` 131/693, ``wordnet`` 155/106, ``tasks+wordnet`` 155/799,
``tasks+wordnet+instances`` 345/989.
"""
from __future__ import annotations

from dataclasses import dataclass

from kg.errors import VariantError
from kg.records import Edge, KGData, Node

TOKENS = ("tasks", "wordnet", "generated", "instances")
DEFAULT = "tasks+wordnet"
ALL = "tasks+wordnet+generated+instances"


@dataclass(frozen=True)
class Variant:
    tokens: frozenset
    min_score: float = 0.0

    @classmethod
    def parse(cls, text: str | "Variant" | None = None, min_score: float = 0.0) -> "Variant":
        if isinstance(text, Variant):
            return text
        text = DEFAULT if text is None else text
        tokens = [t.strip() for t in text.split("+") if t.strip()]
        bad = [t for t in tokens if t not in TOKENS]
        if bad or not tokens:
            raise VariantError(f"unknown graph variant {text!r}: join tokens from {', '.join(TOKENS)} with '+'")
        if not 0.0 <= min_score <= 1.0:
            raise VariantError(f"--min-score must be in [0, 1], got {min_score}")
        return cls(frozenset(tokens), float(min_score))

    @property
    def name(self) -> str:
        return "+".join(t for t in TOKENS if t in self.tokens)

    def keeps_node(self, node: Node) -> bool:
        if node.type in ("class", "task"):
            return True
        if node.type == "concept":
            return "wordnet" in self.tokens
        return "instances" in self.tokens  # instance

    def keeps_edge(self, edge: Edge) -> bool:
        if edge.generated:
            return "generated" in self.tokens and edge.weight >= self.min_score
        return {
            "used_for": "tasks",
            "is_a": "wordnet",
            "instance_of": "instances",
        }[edge.relation] in self.tokens

    def select(self, data: KGData) -> KGData:
        """The records this variant keeps (edges of several sources stay separate records)."""
        out = KGData()
        for node in data.nodes.values():
            if self.keeps_node(node):
                out.add_node(node)
        for edge in data.edges.values():
            if self.keeps_edge(edge) and edge.head in out.nodes and edge.tail in out.nodes:
                out.add_edge(edge)
        return out
