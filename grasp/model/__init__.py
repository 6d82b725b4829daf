"""GCNGrasp and its baselines in plain PyTorch (no compiled ops, no torch_geometric).

The knowledge graph comes only as a ``kg.adjacency.Adjacency``. Typical use::

    from grasp.model import GCNGraspConfig, build_model, encode, text_embeddings
    adj = kg.open(...).adjacency("tasks+wordnet")
    model = build_model("gcngrasp", GCNGraspConfig.cpu(), adj)        # text embeddings cached
    probs = model.score(cloud, grasps, task="pour", object_class="mug.n.04")   # (M,)
"""
from .baselines import MODELS, SGN, RandomScorer, SGNWordEmbedding, build_model
from .base import GraspModel
from .config import EncoderConfig, GCNGraspConfig, SAConfig, preset
from .embeddings import NodeTable, load_word_vectors, text_embeddings
from .errors import ConfigError, EmbeddingError, GraphMismatchError, InputError, ModelError
from .gcn import KnowledgeGCN, adjacency_matrix, normalize_adjacency, replicated_forward
from .gcngrasp import GCNGrasp
from .inputs import GRIPPER_POINTS, Augmentation, Encoded, augment, encode
from .pointnet2 import PointNet2Encoder, encoder_flops

__all__ = [
    "MODELS", "SGN", "RandomScorer", "SGNWordEmbedding", "build_model", "GraspModel",
    "EncoderConfig", "GCNGraspConfig", "SAConfig", "preset", "NodeTable", "load_word_vectors",
    "text_embeddings", "ConfigError", "EmbeddingError", "GraphMismatchError", "InputError",
    "ModelError", "KnowledgeGCN", "adjacency_matrix", "normalize_adjacency", "replicated_forward",
    "GCNGrasp", "GRIPPER_POINTS", "Augmentation", "Encoded", "augment", "encode",
    "PointNet2Encoder", "encoder_flops",
]
