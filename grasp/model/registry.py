"""The grasp models by name: one table read by the CLI, run configs, training, studies, reports
and inference. Adding a model is one :class:`ModelInfo` entry here (plus its class).

Names are spelled with hyphens (``sgn-we``): that is what ``tog train --model`` takes, what a
``RunConfig`` and a run folder record and what :attr:`GraspModel.kind` holds. :func:`canonical`
also accepts the older underscore spelling (``sgn_we``), which checkpoints written before this
table may carry. This module imports nothing heavy (the classes are imported on first build).
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

from .errors import ConfigError


@dataclass(frozen=True)
class ModelInfo:
    name: str  # the one spelling: CLI, RunConfig.model, run folder names, GraspModel.kind
    title: str  # as printed in the result tables
    cls: str  # "module:Class" of the GraspModel subclass, or of the fit/predict class (imported on first use)
    text_embeddings: bool = False  # takes a (V, D) table of node text embeddings
    trainable: bool = True  # has weights to train (False: nothing to train, nothing to load for inference)
    graph_bound: bool = False  # learns one row per graph node: cannot score on a changed graph
    seed_averaged: bool = False  # a study runs it with several seeds and reports their mean (Random, as the paper)
    graph_ablation: bool = False  # a study runs it on every graph variant (Table 3); others use the first variant
    in_default_study: bool = True  # part of `tog ablate`'s default --models
    table_rank: int = 100  # row order in the result tables (the paper's: baselines first)
    network: bool = True  # a torch GraspModel (False: fitted on features by its own fit / predict, the probe)

    def load_class(self):
        """The model class (imports torch)."""
        module, _, attr = self.cls.partition(":")
        return getattr(importlib.import_module(module), attr)


MODELS: dict[str, ModelInfo] = {
    m.name: m
    for m in (
        ModelInfo("gcngrasp", "GCNGrasp", "grasp.model.gcngrasp:GCNGrasp", text_embeddings=True,
                  graph_ablation=True, table_rank=3),
        ModelInfo("sgn", "SGN", "grasp.model.baselines:SGN", graph_bound=True, table_rank=1),
        ModelInfo("sgn-we", "SGN + word embedding", "grasp.model.baselines:SGNWordEmbedding", text_embeddings=True,
                  table_rank=2),
        ModelInfo("random", "Random", "grasp.model.baselines:RandomScorer", trainable=False, seed_averaged=True,
                  table_rank=0),
        ModelInfo("probe", "Geometry probe", "grasp.model.probe:GeometryProbe", trainable=False, network=False,
                  table_rank=-1),
    )
}


def canonical(name: str) -> str:
    """The registered spelling of ``name`` (``SGN_WE`` -> ``sgn-we``); :class:`ConfigError` if unknown."""
    key = str(name).strip().lower().replace("_", "-")
    if key not in MODELS:
        raise ConfigError(f"unknown model {name!r}; choose one of: {', '.join(MODELS)}")
    return key


def get(name: str) -> ModelInfo:
    """The :class:`ModelInfo` of ``name`` (any accepted spelling)."""
    return MODELS[canonical(name)]


def name_of(cls: type) -> str:
    """The registered name of a model class; :class:`ConfigError` for a class not in :data:`MODELS`."""
    path = f"{cls.__module__}:{cls.__qualname__}"
    for m in MODELS.values():
        if m.cls == path:
            return m.name
    raise ConfigError(f"{path} is not a registered model (add it to grasp.model.registry.MODELS)")


def build_model(kind: str, cfg, adjacency, node_embeddings=None, seed: int = 0):
    """A new model of ``kind`` (a name of :data:`MODELS`; ``sgn_we`` is accepted for ``sgn-we``).

    Args:
        cfg: a :class:`~grasp.model.config.GCNGraspConfig`; adjacency: the graph's ``Adjacency``.
        node_embeddings: (V, D) float table in adjacency node order, used by the models with
            ``text_embeddings``; when None it is computed (and cached) with the shipped text model.
        seed: seeds the models that draw random numbers themselves (Random).
    Returns:
        a :class:`~grasp.model.base.GraspModel`.
    """
    if not get(kind).network:
        raise ConfigError(f"{get(kind).title} is not a network: fit it with its own class ({get(kind).cls})")
    return get(kind).load_class().build(cfg, adjacency, node_embeddings, seed)


def table_order() -> list[str]:
    """Model names in the row order of the result tables."""
    return sorted(MODELS, key=lambda n: MODELS[n].table_rank)


def default_study() -> tuple[str, ...]:
    """The models `tog ablate` runs by default, in run order."""
    return tuple(n for n, m in MODELS.items() if m.in_default_study)
