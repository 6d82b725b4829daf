"""Configuration dataclasses for GCNGrasp and its baselines.

Three presets: ``paper()`` (the sizes of the CoRL 2020 paper, about 8 GFLOP per grasp),
``cpu()`` (a model small enough to train on a 2-core laptop) and ``tiny()`` (unit tests).
Every field carries a comment; sizes are counts of points / channels unless said otherwise.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace


@dataclass(frozen=True)
class SAConfig:
    """One multi-scale-grouping set-abstraction level of PointNet++."""

    npoint: int | None  # centroids picked by farthest point sampling; None = global level (one group of all points)
    radii: tuple[float, ...] = ()  # ball radius per scale (unit-sphere units); empty for the global level
    nsample: tuple[int, ...] = ()  # neighbours kept per centroid per scale; empty for the global level
    mlps: tuple[tuple[int, ...], ...] = ((),)  # output widths of the three shared FC layers, one tuple per scale

    def __post_init__(self) -> None:
        if self.npoint is not None and not (len(self.radii) == len(self.nsample) == len(self.mlps)):
            raise ValueError("SAConfig: radii, nsample and mlps need one entry per scale")

    @property
    def out_channels(self) -> int:
        return sum(m[-1] for m in self.mlps)


@dataclass(frozen=True)
class EncoderConfig:
    """PointNet++ (MSG) shape-and-grasp encoder: (B, N, 4) points -> (B, out_dim) embedding."""

    num_points: int = 4096  # object points after resampling; the 7 gripper control points come on top
    sa1: SAConfig = SAConfig(512, (0.1, 0.2, 0.4), (16, 32, 128), ((32, 32, 64), (64, 64, 128), (64, 96, 128)))
    sa2: SAConfig = SAConfig(128, (0.2, 0.4, 0.8), (32, 64, 128), ((64, 64, 128), (128, 128, 256), (128, 128, 256)))
    sa3: SAConfig = SAConfig(None, mlps=((256, 512, 1024),))  # global level over the sa2 centroids
    fc: tuple[int, ...] = (1024, 512)  # hidden FC widths after the global feature; a last FC maps to out_dim
    in_features: int = 1  # per-point features besides xyz: the 0/1 gripper indicator
    bn_momentum: float = 0.1  # BatchNorm momentum in every shared FC / FC layer
    dropout: float = 0.0  # dropout before the last FC of the head (0 = none, as in the paper)
    kind: str = "pointnet2"  # "pointnet2" (the paper's MSG encoder) | "pointnet" (shared MLP + max-pool, no grouping)
    frame: str = "object"  # "object": object frame + 7 gripper points (paper) | "gripper": cloud in the grasp frame
    local_points: int = 0  # gripper frame: of num_points, this many nearest to the grasp centre (the local crop)
    frame_scale: float = 0.25  # gripper frame: metres per input unit
    context: str = "gripper"  # gripper frame: global points (and the 7 gripper points) in the "gripper" frame, the
    #   object's "principal"-axis frame, an "upright" one (z up, x the long horizontal axis) or the data's own
    #   "object" axes (grasp.model.inputs.context_frame; only the last depends on the object's pose)
    mlp: tuple[int, ...] = (64, 128, 256)  # pointnet: widths of the shared per-point MLP
    local_shape: bool = False  # gripper frame: every object point carries its local shape descriptors (the spread
    #   of its neighbourhood at two scales, grasp.model.local_shape) as 6 more channels after xyz; in_features
    #   counts them (RunConfig.local_shape adjusts it)


@dataclass(frozen=True)
class GCNGraspConfig:
    """The whole model: encoder -> grasp node -> L-layer GCN over the knowledge graph -> evaluator."""

    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    gcn_hidden: int = 128  # K: width of every GCN layer and of the evaluator
    gcn_layers: int = 6  # L: number of graph-convolution layers
    gcn_bias: bool = True  # add a bias after propagation, ReLU(Â H W + b) (the release's GCNConv default)
    gcn_sparse: bool = True  # propagate with a sparse Â (True) or a dense (V+1)x(V+1) one (False)
    edge_weight: str = "binary"  # "binary": A_ij = 1 per edge (paper); "score": A_ij = edge_score (generated edges)
    evaluator_layers: int = 3  # FC layers of the evaluator: K -> K ... -> 1, then a sigmoid
    sgn_embed_dim: int = 300  # width of the learned task / class embeddings of the SGN baseline
    finetune_embeddings: bool = False  # train the node text embeddings (False: frozen, as in the paper)
    fusion: str = "graph"  # how task and class reach the score: "graph" (paper: evaluator on the grasp node
    #   after the GCN) | "nodes" (GCN over the knowledge graph alone; evaluator on [shape | task node | class node])
    augment: str = "paper"  # training augmentation, a name in grasp.model.inputs.AUGMENTATIONS
    pose_features: bool = False  # join the geometry probe's 14 pose features (grasp.model.probe.object_features),
    #   through a small MLP, to the shape embedding before the task and class are fused (they ride as extra
    #   input channels after the encoder's: points (B, N, 3 + in_features + 14))
    support_features: bool = False  # join the grasp's 4 features against gravity (grasp.model.support: height on
    #   the object, approach and closing directions against up, the object's height) the same way, after the
    #   pose features if both are on; up is +z in the training data, the table's normal in `tog infer`
    node_embed: int = 0  # fusion film: width of a learned embedding per graph node (zero at start) joined to the
    #   GCN output and text embedding of the task and class (SGN's free task embeddings); 0 = none
    transfer: str = "none"  # "graph": task / class nodes unseen in training borrow the node outputs of the seen
    #   ones whose graph neighbours they share (grasp.model.transfer; fusion nodes / film only) | "graph+text":
    #   weighted by the mean of that similarity and their text embeddings' cosine | "none"
    transfer_tau: float = 0.05  # softmax temperature over the Jaccard similarities of the transfer
    lr: float = 1e-4  # Adam learning rate suggested to the trainer
    weight_decay: float = 0.0  # Adam weight decay suggested to the trainer

    @staticmethod
    def paper() -> "GCNGraspConfig":
        """The paper's sizes (Section 4, Implementation Details)."""
        return GCNGraspConfig()

    @staticmethod
    def cpu() -> "GCNGraspConfig":
        """About 60x fewer encoder FLOPs than the paper (512 points, narrow layers) and a GCN of
        width 64: the default study trains 20 models on a 2-core CPU in about a quarter of an hour.
        (With the encoder this small the GCN, run once per grasp-task pair, would dominate at K=128.)"""
        enc = EncoderConfig(
            num_points=512,
            sa1=SAConfig(128, (0.1, 0.2, 0.4), (8, 16, 32), ((16, 16, 32), (16, 16, 32), (16, 24, 32))),
            sa2=SAConfig(32, (0.2, 0.4, 0.8), (8, 16, 32), ((32, 32, 64), (32, 32, 64), (32, 48, 64))),
            sa3=SAConfig(None, mlps=((64, 128, 256),)),
            fc=(256, 128),
        )
        return GCNGraspConfig(encoder=enc, gcn_hidden=64, gcn_layers=6, lr=1e-3)

    @staticmethod
    def fast() -> "GCNGraspConfig":
        """The best recipe of the research of issue 14 (not yet at its targets): a local crop (128 points
        of the 8 cm ball about the grasp centre, in the grasp's frame) plus global context (128 object
        points and the 7 gripper points in the object's principal-axis frame), a PointNet with one
        max-pool per kind of point, mild augmentation (the jaw-swap symmetry, small jitter, <= 20 %
        dropout), and FiLM: the GCN's task and class node embeddings (with their own text
        embeddings and a learned embedding per node) scale and shift the shape features; tasks and
        classes unseen in training borrow the node outputs of the seen ones whose graph neighbours
        they share and whose text is close (``transfer="graph+text"``, since 20 December 2026: held-out
        task same-grasp AUC over three fold assignments 0.634 against 0.599 with the graph alone,
        fold means; held-out instance 0.785 / 0.790 against 0.793 / 0.788); the grasp's height on the object
        and its directions against gravity join the shape embedding (``support_features``, since 21 December
        2026: held-out instance 0.803 / 0.792 against 0.777 / 0.781, means of three training seeds); every
        object point carries its local shape descriptors (``local_shape``, since 21 December 2026: held-out
        instance same-grasp +0.02-0.03 over two training seeds, see the README)."""
        enc = EncoderConfig(num_points=256, kind="pointnet", frame="gripper", local_points=128,
                            in_features=2 + 6, mlp=(64, 128, 256), fc=(256,), context="principal",
                            local_shape=True)  # in_features: the crop and kind flags, the 6 descriptors
        return GCNGraspConfig(encoder=enc, gcn_hidden=128, gcn_layers=2, fusion="film", augment="mild", lr=1e-3,
                              node_embed=64, transfer="graph+text", support_features=True)

    @staticmethod
    def tiny() -> "GCNGraspConfig":
        """Unit-test size: a few MFLOP per grasp."""
        enc = EncoderConfig(
            num_points=128,
            sa1=SAConfig(32, (0.2, 0.4), (8, 16), ((8, 8, 16), (8, 8, 16))),
            sa2=SAConfig(8, (0.4, 0.8), (8, 16), ((16, 16, 32), (16, 16, 32))),
            sa3=SAConfig(None, mlps=((32, 32, 64),)),
            fc=(64, 32),
        )
        return GCNGraspConfig(encoder=enc, gcn_hidden=16, gcn_layers=3, sgn_embed_dim=8, lr=1e-3)

    def with_(self, **changes) -> "GCNGraspConfig":
        """A copy with some fields changed (``cfg.with_(gcn_layers=2)``)."""
        return replace(self, **changes)


FUSIONS = ("graph", "nodes", "film")  # GCNGraspConfig.fusion
TRANSFERS = ("none", "graph", "graph+text")  # GCNGraspConfig.transfer (grasp.model.transfer)
AUGMENT_NAMES = ("paper", "mild", "none")  # the keys of grasp.model.inputs.AUGMENTATIONS (torch-free copy)

PRESETS = {"paper": GCNGraspConfig.paper, "cpu": GCNGraspConfig.cpu, "fast": GCNGraspConfig.fast,
           "tiny": GCNGraspConfig.tiny}


def preset(name: str) -> GCNGraspConfig:
    from .errors import ConfigError

    if name not in PRESETS:
        raise ConfigError(f"unknown model preset {name!r}; choose one of: {', '.join(PRESETS)}")
    return PRESETS[name]()
