"""What every grasp model shares: node lookup by name, ``score`` on candidate grasps, the loss.

All models (GCNGrasp, SGN, SGN + word embedding, Random) take the same tensors::

    logits = model(points, task_idx, class_idx)
    #   points:    (B, N, 4)  encoded inputs (see inputs.encode / inputs.augment)
    #   task_idx:  (B,) int64 node index of the task in the graph (Adjacency.index)
    #   class_idx: (B,) int64 node index of the object class
    #   logits:    (B,) float, P(suitable) = sigmoid(logits)
    loss = model.loss(logits, labels)   # binary cross entropy, labels (B,) in {0, 1}

so a trainer never branches on the model kind.  The graph's identity (variant, digest, node
names) is saved in the state dict; loading a checkpoint into a model of another graph raises
:class:`GraphMismatchError`.
"""
from __future__ import annotations

import difflib

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from .config import GCNGraspConfig
from .errors import GraphMismatchError, InputError, UnknownNodeError
from .inputs import encode_for
from .probe import POSE_FEATURES
from .support import SUPPORT_FEATURES, UP


def append_features(points: torch.Tensor, f: torch.Tensor) -> torch.Tensor:
    """Per-grasp features ``f`` appended to every point row of its grasp's input.

    Shapes:
        points: (M, N, C), f: (M, F) -> (M, N, C + F)
    """
    return torch.cat([points, f.to(points.dtype)[:, None, :].expand(-1, points.shape[1], -1)], dim=-1)


def model_inputs(cfg: GCNGraspConfig, cloud, grasps, seed: int | torch.Generator | None = 0, up=UP) -> torch.Tensor:
    """What a model of ``cfg`` reads for M grasps of one object: the encoder's points
    (:func:`grasp.model.inputs.encode_for`) with the per-grasp features it asks for appended.

    Shapes:
        cloud: (N, 3+), grasps: (M, 4, 4) or (4, 4) -> (M, N_in, 3 + in_features + extra_features(cfg))
    """
    pts = encode_for(cfg.encoder, cloud, grasps, seed)
    f = grasp_features(cfg, cloud, grasps, up)  # (M, F) or None
    return pts if f is None else append_features(pts, f)


def extra_features(cfg: GCNGraspConfig) -> int:
    """How many per-grasp numbers ride after the encoder's channels: the probe's pose features
    (``cfg.pose_features``), then the support features (``cfg.support_features``)."""
    return (POSE_FEATURES if cfg.pose_features else 0) + (len(SUPPORT_FEATURES) if cfg.support_features else 0)


def grasp_features(cfg: GCNGraspConfig, cloud, grasps, up=UP) -> torch.Tensor | None:
    """The per-grasp features ``cfg`` asks for (:func:`extra_features`), or None when it asks for none;
    ``up``: the support's up direction in the cloud's frame (:mod:`grasp.model.support`).

    Shapes:
        cloud: (N, 3+), grasps: (M, 4, 4) or (4, 4) -> (M, F) float32
    """
    if not extra_features(cfg):
        return None
    from .probe import object_features
    from .support import support_features

    g = np.asarray(grasps.cpu() if isinstance(grasps, torch.Tensor) else grasps, dtype=float).reshape(-1, 4, 4)
    c = cloud.cpu().numpy() if isinstance(cloud, torch.Tensor) else np.asarray(cloud)
    parts = ([object_features(c, g)] if cfg.pose_features else []) + \
        ([support_features(c, g, up)] if cfg.support_features else [])
    return torch.from_numpy(np.concatenate(parts, axis=1))  # (M, F)

_KINDS = {"task": "task", "class": "object class"}


def node_table(adjacency, node_embeddings: torch.Tensor | None) -> torch.Tensor:
    """``node_embeddings`` (V, D), or when None the cached text embeddings of the nodes (their
    labels with their glosses, :func:`~grasp.model.embeddings.text_embeddings`)."""
    if node_embeddings is None:
        from .embeddings import text_embeddings

        return text_embeddings(adjacency)
    return node_embeddings


class GraspModel(nn.Module):
    """Base class. Subclasses implement ``forward(points, task_idx, class_idx) -> logits``.

    :attr:`kind` is the model's name, read from :data:`grasp.model.registry.MODELS` (the one
    place it is spelled); ``reads_points`` is False for a model whose scores ignore the inputs'
    points (a trainer may then skip encoding them).
    """

    reads_points = True

    @property
    def kind(self) -> str:
        """The name :data:`~grasp.model.registry.MODELS` registers this class under (``sgn-we``)."""
        from .registry import name_of

        return name_of(type(self))

    @classmethod
    def build(cls, cfg: GCNGraspConfig, adjacency, node_embeddings: torch.Tensor | None = None,
              seed: int = 0) -> "GraspModel":
        """The one constructor call :func:`grasp.model.build_model` makes; a model that takes text
        embeddings or a seed overrides it."""
        return cls(cfg, adjacency)

    def __init__(self, cfg: GCNGraspConfig, adjacency):
        super().__init__()
        self.cfg = cfg
        self.graph_variant = adjacency.variant
        self.graph_digest = adjacency.digest
        self.node_names = tuple(adjacency.names)
        self._adjacency = adjacency

    # ---- graph identity in checkpoints --------------------------------------------------------
    def get_extra_state(self):
        return {"variant": self.graph_variant, "digest": self.graph_digest, "kind": self.kind}

    def set_extra_state(self, state) -> None:
        if state.get("digest") != self.graph_digest:
            raise GraphMismatchError(
                f"checkpoint was trained on graph {state.get('variant')!r} "
                f"(digest {str(state.get('digest'))[:12]}), this model uses {self.graph_variant!r} "
                f"(digest {self.graph_digest[:12]})")
        kind = str(state.get("kind", self.kind)).replace("_", "-")  # checkpoints of before the registry: sgn_we
        if kind != self.kind:
            raise GraphMismatchError(f"checkpoint holds a {kind} model, not {self.kind}")

    # ---- names -> node indices ------------------------------------------------------------------
    def state_for_graph(self, state: dict) -> dict:
        """A checkpoint's ``state_dict`` of this kind of model, trained on *another* graph (a user
        added a class or a task), made to fit this model's graph: every learned weight is kept;
        the node table is this graph's (frozen text embeddings: identical rows for the nodes both
        graphs share) and so is the graph identity. Models with per-node state extend it."""
        own = self.state_dict()
        out = {k: v for k, v in state.items() if k not in ("_extra_state", "nodes.table")}
        if "nodes.table" in own:
            out["nodes.table"] = own["nodes.table"]
        out["_extra_state"] = dict(own["_extra_state"])
        return out

    def resolve(self, name: str, node_type: str) -> int:
        """Node index of a task / object class given by node name (``mug.n.04``) or unique label."""
        adj = self._adjacency
        i = adj.index_of_type(name, node_type)
        if i is not None:
            return i
        allowed = adj.nodes_of_type(node_type)
        by_label = [n for n in allowed if adj.labels[adj.index(n)].lower() == str(name).lower()]
        if len(by_label) == 1:
            return adj.index(by_label[0])
        hint = difflib.get_close_matches(str(name), allowed, n=3, cutoff=0.5)
        if len(by_label) > 1:
            hint = by_label
        raise UnknownNodeError(str(name), hint, kind=f"{_KINDS[node_type]} in graph {adj.variant!r}")

    def node_indices(self, tasks, classes) -> tuple[torch.Tensor, torch.Tensor]:
        """(B,) int64 task and class indices from lists of names (a single str is broadcast)."""
        if isinstance(tasks, str):
            tasks = [tasks]
        if isinstance(classes, str):
            classes = [classes]
        t = [self.resolve(x, "task") for x in tasks]
        c = [self.resolve(x, "class") for x in classes]
        if len(t) != len(c):
            if len(t) == 1:
                t = t * len(c)
            elif len(c) == 1:
                c = c * len(t)
            else:
                raise InputError(f"{len(t)} tasks but {len(c)} object classes")
        return torch.tensor(t, dtype=torch.long), torch.tensor(c, dtype=torch.long)

    @property
    def in_channels(self) -> int:
        """Channels of an input point: xyz, the encoder's features, then the per-grasp features if any
        (:func:`extra_features`)."""
        return 3 + self.cfg.encoder.in_features + extra_features(self.cfg)

    def _pose_mlp(self, out_dim: int) -> None:
        """With ``cfg.pose_features`` or ``cfg.support_features``: the MLP that adds the per-grasp
        features to the shape embedding."""
        f = extra_features(self.cfg)
        if f:
            self.pose_mlp = nn.Sequential(nn.BatchNorm1d(f, momentum=self.cfg.encoder.bn_momentum),
                                          nn.Linear(f, 128), nn.ReLU(inplace=True), nn.Linear(128, out_dim))

    def shape(self, points: torch.Tensor) -> torch.Tensor:
        """The shape embedding of encoded inputs: ``(B, N, in_channels) -> (B, D)``; with
        per-grasp features their MLP image is added (they are the same on every point row)."""
        if not extra_features(self.cfg):
            return self.encoder(points)
        c = 3 + self.cfg.encoder.in_features
        return self.encoder(points[..., :c]) + self.pose_mlp(points[:, 0, c:])

    def check_inputs(self, points: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> None:
        c = self.in_channels
        if points.dim() != 3 or (points.shape[-1] != c and self.reads_points):
            raise InputError(f"points must be (B, N, {c}), got {tuple(points.shape)}")
        B, V = points.shape[0], len(self.node_names)
        for n, t in (("task_idx", task_idx), ("class_idx", class_idx)):
            if t.shape != (B,):
                raise InputError(f"{n} must have shape ({B},), got {tuple(t.shape)}")
            if t.dtype != torch.long or (t < 0).any() or (t >= V).any():
                raise InputError(f"{n} must hold int64 node indices in [0, {V})")

    # ---- shape once, many tasks ----------------------------------------------------------------
    def judge(self, shape: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        """Logits from shape embeddings: ``(B, D), (B,), (B,) -> (B,)`` (the part after the encoder)."""
        raise NotImplementedError

    def forward(self, points: torch.Tensor, task_idx: torch.Tensor, class_idx: torch.Tensor) -> torch.Tensor:
        """Shapes: points (B, N, 4), task_idx (B,), class_idx (B,) -> logits (B,)."""
        self.check_inputs(points, task_idx, class_idx)
        return self.judge(self.shape(points), task_idx, class_idx)

    def forward_grouped(self, points: torch.Tensor, group: torch.Tensor, task_idx: torch.Tensor,
                        class_idx: torch.Tensor) -> torch.Tensor:
        """Encode each grasp once and judge it for several tasks.

        The shape embedding depends on the cloud and the grasp only, not on the task, so a grasp
        labelled for T tasks needs one encoder pass instead of T.

        Shapes:
            points: (G, N, 4) one input per grasp; group: (B,) int64 grasp of each pair;
            task_idx, class_idx: (B,) -> logits (B,)
        """
        if group.dim() != 1 or group.dtype != torch.long or (group < 0).any() or (group >= points.shape[0]).any():
            raise InputError(f"group must be (B,) int64 indices into the {points.shape[0]} grasps")
        self.check_inputs(points[:1].expand(group.shape[0], -1, -1), task_idx, class_idx)
        shape = self.shape(points)  # (G, D)
        return self.judge(shape[group], task_idx, class_idx)  # (B,)

    # ---- training ------------------------------------------------------------------------------
    @staticmethod
    def loss(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
        """Binary cross entropy on logits (= sigmoid + BCE, stable). (B,), (B,) -> scalar."""
        return F.binary_cross_entropy_with_logits(logits, labels.to(logits.dtype))

    def optimizer(self) -> torch.optim.Optimizer | None:
        """Adam over the trainable parameters (None for models without any, e.g. Random): PyTorch's
        fused kernel where the parameters' device has one (CPU and CUDA; the same update, rounded
        in another order: a `fast` model's step 0.9 ms against 5.4-6.0 ms for the per-tensor loop
        on the 2-core AMD EPYC VM), else the per-tensor loop."""
        params = [p for p in self.parameters() if p.requires_grad]
        if not params:
            return None
        fused = all(p.device.type in ("cpu", "cuda") and p.dtype.is_floating_point for p in params)
        return torch.optim.Adam(params, lr=self.cfg.lr, weight_decay=self.cfg.weight_decay, fused=fused or None)

    # ---- inference -----------------------------------------------------------------------------
    @property
    def device(self) -> torch.device:
        for t in (*self.parameters(), *self.buffers()):
            return t.device
        return torch.device("cpu")

    def score(self, cloud, grasps, task: str, object_class: str, *, batch_size: int = 25,
              seed: int | torch.Generator | None = 0, up=UP) -> np.ndarray:
        """P(grasp suits task) for M candidate grasps of one object.

        Args:
            cloud: (N, 3+) object cloud, metres, object frame (extra columns such as RGB ignored).
            grasps: (M, 4, 4) candidate poses in the same frame (or one (4, 4)).
            task: task node name or label (``pour``); object_class: class node name or label.
            batch_size: grasps per forward pass (inference memory ~25 MB per grasp at the paper size).
            seed: seed of the cloud resampling (shared by all M grasps).
            up: (3,) the up direction in the cloud's frame (the normal of the table it stands on),
                read by models with ``support_features`` (:mod:`grasp.model.support`); default +z.
        Returns:
            (M,) float32 array in [0, 1].
        """
        dev = self.device
        t, c = (x.to(dev) for x in self.node_indices(task, object_class))
        enc_points = model_inputs(self.cfg, cloud, grasps, seed, up)
        was_training = self.training
        self.eval()
        try:
            out = []
            with torch.inference_mode():
                for i in range(0, enc_points.shape[0], batch_size):
                    p = enc_points[i:i + batch_size].to(dev)  # (b, n+7, 4)
                    b = p.shape[0]
                    out.append(torch.sigmoid(self(p, t.expand(b), c.expand(b))))
        finally:
            self.train(was_training)
        return torch.cat(out).float().cpu().numpy()
