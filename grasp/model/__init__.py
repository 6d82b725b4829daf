"""GCNGrasp and its baselines in plain PyTorch (no compiled ops, no torch_geometric).

The knowledge graph comes only as a ``kg.adjacency.Adjacency``. Typical use::

    from grasp.model import GCNGraspConfig, build_model, encode, text_embeddings
    adj = kg.open(...).adjacency("tasks+wordnet")
    model = build_model("gcngrasp", GCNGraspConfig.cpu(), adj)        # text embeddings cached
    probs = model.score(cloud, grasps, task="pour", object_class="mug.n.04")   # (M,)

The names below are imported from their modules on first access, so that ``grasp.model.registry``
(the model names) and ``grasp.model.config`` (the presets) can be read without importing torch.

Modules: :mod:`~grasp.model.registry` (model names), :mod:`~grasp.model.config` (sizes, presets),
:mod:`~grasp.model.base` (what every model shares), :mod:`~grasp.model.gcngrasp`,
:mod:`~grasp.model.baselines`, :mod:`~grasp.model.pointnet2`, :mod:`~grasp.model.gcn`,
:mod:`~grasp.model.inputs` (encoding clouds and grasps), :mod:`~grasp.model.embeddings`,
:mod:`~grasp.model.errors`. A run's checkpoints: :mod:`grasp.experiments.checkpoint`.
"""
from __future__ import annotations

import importlib

# public name -> the module (in this package) that defines it
_EXPORTS = {
    "MODELS": "registry", "ModelInfo": "registry", "build_model": "registry",
    "SGN": "baselines", "RandomScorer": "baselines", "SGNWordEmbedding": "baselines",
    "GraspModel": "base",
    "EncoderConfig": "config", "GCNGraspConfig": "config", "SAConfig": "config", "preset": "config",
    "NodeTable": "embeddings", "load_word_vectors": "embeddings", "text_embeddings": "embeddings",
    "ConfigError": "errors", "EmbeddingError": "errors", "GraphMismatchError": "errors", "InputError": "errors",
    "ModelError": "errors",
    "KnowledgeGCN": "gcn", "adjacency_matrix": "gcn", "normalize_adjacency": "gcn", "replicated_forward": "gcn",
    "GCNGrasp": "gcngrasp",
    "GRIPPER_POINTS": "inputs", "Augmentation": "inputs", "Encoded": "inputs", "augment": "inputs", "encode": "inputs",
    "PointNet2Encoder": "pointnet2", "encoder_flops": "pointnet2",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
