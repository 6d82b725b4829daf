"""JSON shapes of the API (pydantic): request validation for edits and the OpenAPI document.

Edit operations are one model per ``op`` (a discriminated union); :mod:`kg.edit_ops` is what
carries them out. Response models document the read routes (the answers themselves are cached
bytes, see :mod:`service.answers`).
"""
from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

NodeType = Literal["class", "concept", "task", "instance"]
Relation = Literal["is_a", "used_for", "instance_of"]
Score = Annotated[float, Field(ge=0.0, le=1.0)]


class _Op(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class AddClass(_Op):
    op: Literal["add-class"]
    synset: str = Field(min_length=1, description="WordNet synset (cleaver.n.01) or an unambiguous lemma")
    label: str | None = None


class AddTask(_Op):
    op: Literal["add-task"]
    task: str = Field(min_length=1)
    like: str | None = Field(None, description="copy the Used-For edges of this task")
    label: str | None = None


class Link(_Op):
    op: Literal["link"]
    head: str = Field(min_length=1, description="object class or concept (mug, mug.n.04)")
    task: str = Field(min_length=1)


class Unlink(_Op):
    op: Literal["unlink"]
    head: str = Field(min_length=1)
    task: str = Field(min_length=1)


class RemoveClass(_Op):
    op: Literal["remove-class"]
    cls: str = Field(alias="class", min_length=1)


class RemoveTask(_Op):
    op: Literal["remove-task"]
    task: str = Field(min_length=1)


class ImportEdges(_Op):
    op: Literal["import-edges"]
    rows: list[dict[str, Any] | list[Any]] = Field(
        description="COMET rows: {head, relation, tail, score?} (or tails/generations + scores) or [head, relation, tail, score?]")
    source: str = Field("comet", min_length=1, description="recorded as source generated:SOURCE")
    min_score: Score = 0.0
    name: str | None = Field(None, description="name recorded in the edges' evidence (import:NAME.jsonl:LINE)")


class NodeRecord(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1)
    type: NodeType
    label: str
    source: str = Field(min_length=1)
    instance_count: int | None = Field(None, ge=0)
    gloss: str | None = None


class EdgeRecord(BaseModel):
    model_config = ConfigDict(extra="forbid")
    head: str = Field(min_length=1)
    relation: Relation
    tail: str = Field(min_length=1)
    source: str = Field(min_length=1)
    score: Score | None = None
    evidence: str | None = None


class EdgeKey(BaseModel):
    model_config = ConfigDict(extra="ignore")
    head: str = Field(min_length=1)
    relation: Relation
    tail: str = Field(min_length=1)
    source: str = Field(min_length=1)


class AddNode(_Op):
    op: Literal["add-node"]
    node: NodeRecord


class RemoveNode(_Op):
    op: Literal["remove-node"]
    name: str = Field(min_length=1)


class AddEdge(_Op):
    op: Literal["add-edge"]
    edge: EdgeRecord


class RemoveEdge(_Op):
    op: Literal["remove-edge"]
    edge: EdgeKey


EditOp = Annotated[AddClass | AddTask | Link | Unlink | RemoveClass | RemoveTask | ImportEdges | AddNode | RemoveNode | AddEdge | RemoveEdge, Field(discriminator="op")]


def op_dict(op: BaseModel) -> dict:
    """A validated operation as the dict :func:`kg.edit_ops.plan` takes."""
    return op.model_dump(by_alias=True, exclude_none=False)


# ---------------------------------------------------------------------------- responses (docs)
class ErrorOut(BaseModel):
    error: str = Field(description="one line, fit for a user")
    type: str | None = Field(None, description="the error's kind (UnknownNodeError, ...)")
    suggestions: list[str] | None = Field(None, description="close names, for an unknown node")
    candidates: list[str] | None = Field(None, description="the matching nodes, for an ambiguous name")


class Health(BaseModel):
    status: Literal["ok"]
    backend: str
    version: str = Field(description="graph version: a digest of every record (also the ETag)")
    uptime_s: float
    writable: bool = Field(description="edits are accepted (a token is configured and the store is writable)")
    nodes: int
    edges: int
    commits: int


class TaskOut(BaseModel):
    task: str
    label: str
    score: float
    direct: bool
    evidence: list[dict] | None = Field(None, description="with explain=1: the edge or Is-A path behind the task")


class AffordsOut(BaseModel):
    node: str
    variant: str
    tasks: list[TaskOut]


class UsedForOut(BaseModel):
    task: str
    variant: str
    classes: list[dict]


class EditOpReport(BaseModel):
    op: str
    added_nodes: list[str]
    removed_nodes: list[str]
    changed_nodes: list[str]
    added_edges: list[list]
    removed_edges: list[list]


class EditResult(BaseModel):
    version: str = Field(description="the graph version right after this change")
    changed: bool
    ops: list[EditOpReport]
