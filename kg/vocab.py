"""The small vocabulary of the tog knowledge graph, and how names become IRIs.

Node types (``rdf:type``):
    ``tog:ObjectClass``    an object category of the dataset, a WordNet synset (``mug.n.04``)
    ``tog:Concept``        a further WordNet hypernym in the hierarchy (``container.n.01``)
    ``tog:Task``           a task a grasp is for (``pour``, ``pick up``)
    ``tog:ObjectInstance`` one physical object of a dataset (``025_rolling_pin``)

Relations (direct triples, always asserted):
    Is-A        ``rdfs:subClassOf``  class/concept -> concept (WordNet hypernym)
    Used-For    ``tog:usedFor``      class/concept -> task
    instance-of ``tog:instanceOf``   instance -> class

Node attributes: ``tog:name`` (the identifier, e.g. ``mug.n.04``), ``rdfs:label``,
``tog:source``, ``tog:instanceCount`` (classes), ``tog:gloss`` (optional).

Provenance: every edge also has an annotation resource ``tog:Edge`` (IRI derived from the
edge and its source) with ``tog:head``, ``tog:relation``, ``tog:tail``, ``tog:source`` and
optionally ``tog:score`` (0..1) and ``tog:evidence``. In quad stores each triple lives in the
named graph of its source (``https://w3id.org/tog/source/<source>``), so an ablation is a
choice of graphs; in a Turtle file the annotations keep the sources apart.

Sources: ``taskgrasp`` (classes and tasks of the dataset), ``stage1`` (crowdsourced Used-For,
the paper's Stage 1), ``wordnet`` (Is-A and hypernym concepts), ``user`` (edits), ``instances``
(object instances of a dataset), ``generated:<generator>`` (proposed edges with a score).

Identifiers contain dots (``mug.n.04``); queries always use full IRIs, never prefixed names.
"""
from __future__ import annotations

import hashlib
from urllib.parse import quote, unquote

BASE = "https://w3id.org/tog/"
VOCAB = BASE + "vocab#"
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
RDFS_LABEL = "http://www.w3.org/2000/01/rdf-schema#label"
RDFS_SUBCLASSOF = "http://www.w3.org/2000/01/rdf-schema#subClassOf"
XSD = "http://www.w3.org/2001/XMLSchema#"

# node type name -> (class IRI, IRI prefix of its nodes). The order is the type id of
# ``kg.adjacency.Adjacency.node_type`` and the node order of an export: never reorder.
NODE_TYPES = {
    "class": (VOCAB + "ObjectClass", BASE + "synset/"),
    "concept": (VOCAB + "Concept", BASE + "synset/"),
    "task": (VOCAB + "Task", BASE + "task/"),
    "instance": (VOCAB + "ObjectInstance", BASE + "instance/"),
}
TYPE_BY_IRI = {iri: name for name, (iri, _) in NODE_TYPES.items()}
TYPE_ID = {name: i for i, name in enumerate(NODE_TYPES)}  # "class" -> 0, ..., "instance" -> 3
HIERARCHY_TYPES = ("class", "concept")  # the node types Is-A joins
ROOT = "entity.n.01"  # the root of the Is-A hierarchy (WordNet's)

# relation name -> predicate IRI. The order is the relation id of ``Adjacency.edge_type``.
RELATIONS = {
    "is_a": RDFS_SUBCLASSOF,
    "used_for": VOCAB + "usedFor",
    "instance_of": VOCAB + "instanceOf",
}
RELATION_BY_IRI = {iri: name for name, iri in RELATIONS.items()}
RELATION_ID = {name: i for i, name in enumerate(RELATIONS)}  # "is_a" -> 0, "used_for" -> 1, "instance_of" -> 2
# which node types a relation may join (head types, tail types)
RELATION_ENDPOINTS = {
    "is_a": ({"class", "concept"}, {"class", "concept"}),
    "used_for": ({"class", "concept"}, {"task"}),
    "instance_of": ({"instance"}, {"class", "concept"}),
}

P_NAME = VOCAB + "name"
P_SOURCE = VOCAB + "source"
P_INSTANCE_COUNT = VOCAB + "instanceCount"
P_GLOSS = VOCAB + "gloss"
EDGE_CLASS = VOCAB + "Edge"
P_HEAD = VOCAB + "head"
P_RELATION = VOCAB + "relation"
P_TAIL = VOCAB + "tail"
P_SCORE = VOCAB + "score"
P_EVIDENCE = VOCAB + "evidence"

SOURCE_PREFIX = BASE + "source/"
EDGE_PREFIX = BASE + "edge/"

CURATED_SOURCES = ("taskgrasp", "stage1", "wordnet", "user", "instances")
GENERATED_PREFIX = "generated:"


def node_iri(name: str, node_type: str) -> str:
    """IRI of a node. Classes and concepts share the synset namespace (a concept can become a class)."""
    return NODE_TYPES[node_type][1] + quote(name, safe="._-~")


def name_from_iri(iri: str) -> str:
    for _, prefix in NODE_TYPES.values():
        if iri.startswith(prefix):
            return unquote(iri[len(prefix):])
    raise ValueError(f"not a tog node IRI: {iri}")


def source_iri(source: str) -> str:
    return SOURCE_PREFIX + quote(source, safe="._-~:")


def source_from_iri(iri: str) -> str:
    if not iri.startswith(SOURCE_PREFIX):
        raise ValueError(f"not a tog source IRI: {iri}")
    return unquote(iri[len(SOURCE_PREFIX):])


def edge_iri(head: str, relation: str, tail: str, source: str) -> str:
    key = "\x1f".join((head, relation, tail, source)).encode()
    return EDGE_PREFIX + hashlib.sha1(key).hexdigest()[:20]


def is_generated(source: str) -> bool:
    return source.startswith(GENERATED_PREFIX)


def task_name(label: str) -> str:
    """``pick up`` -> ``pick_up`` (task identifiers use underscores, labels spaces)."""
    return "_".join(label.strip().lower().split())


def label_of(name: str) -> str:
    """Default label: ``beer_mug.n.01`` -> ``beer mug``; ``pick_up`` -> ``pick up``."""
    base = name.split(".")[0] if ".n." in name else name
    return base.replace("_", " ")
