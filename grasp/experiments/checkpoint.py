"""A run's model: built from its :class:`~grasp.experiments.config.RunConfig`, its weights saved
and loaded safely. Training and inference both come here; neither imports the other.

    model, mcfg = build(cfg, adj)                 # the run's untrained model, seeded with cfg.seed
    save_checkpoint(path, {"model": model.state_dict(), "optimizer": ..., "epoch": 3, "config": ...})
    state = load_checkpoint(path)                 # a dict of tensors and plain values

Checkpoints are written atomically (a reader sees the old file or the new one) and read with
``torch.load(weights_only=True)``: a checkpoint is never unpickled as arbitrary objects.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import torch

from grasp.experiments.config import RunConfig
from grasp.experiments.errors import RunError

CHECKPOINT = "checkpoint.pt"  # the file name inside a run folder


def build(cfg: RunConfig, adj, seed: int | None = None, point_channels: int = 0):
    """``(model, model config)`` of a run on the graph ``adj``: the preset (with ``cfg.lr``), text
    (with ``cfg.augment`` / ``fusion`` / ``pose_features`` / ``support_features`` / ``local_shape`` / ``points`` when set), text
    embeddings (of ``cfg.node_text``) for the models that take them, weights initialised from ``seed`` (default ``cfg.seed``);
    with ``cfg.members`` = K > 1 a :class:`~grasp.model.ensemble.Ensemble` of the K models of seeds ``seed .. seed + K - 1``.
    ``point_channels``: per-point input channels beyond the encoding's (:attr:`Inputs.point_channels`)."""
    from grasp.model import build_model, preset, text_embeddings
    from grasp.model.registry import get

    seed = cfg.seed if seed is None else seed
    if cfg.members > 1:  # a deep ensemble: member k is the single model of seed + k
        from grasp.model.ensemble import Ensemble

        one = replace(cfg, members=1)
        members = [build(one, adj, seed + k, point_channels) for k in range(cfg.members)]
        return Ensemble([m for m, _ in members]), members[0][1]
    mcfg = preset(cfg.preset)
    if cfg.lr is not None:
        mcfg = mcfg.with_(lr=cfg.lr)
    if cfg.augment is not None:
        mcfg = mcfg.with_(augment=cfg.augment)
    if cfg.fusion is not None:
        mcfg = mcfg.with_(fusion=cfg.fusion)
    if cfg.pose_features is not None:
        mcfg = mcfg.with_(pose_features=cfg.pose_features)
    if cfg.support_features is not None:
        mcfg = mcfg.with_(support_features=cfg.support_features)
    if cfg.transfer is not None:
        mcfg = mcfg.with_(transfer=cfg.transfer)
    if cfg.local_shape is not None and cfg.local_shape != mcfg.encoder.local_shape:
        from grasp.model.local_shape import CHANNELS

        if mcfg.encoder.frame != "gripper":
            raise RunError(f"local_shape needs a gripper-frame encoder; preset {cfg.preset!r} has the {mcfg.encoder.frame} frame")
        step = CHANNELS if cfg.local_shape else -CHANNELS
        mcfg = mcfg.with_(encoder=replace(mcfg.encoder, local_shape=cfg.local_shape,
                                          in_features=mcfg.encoder.in_features + step))
    if cfg.points is not None and cfg.points != mcfg.encoder.num_points:
        mcfg = mcfg.with_(encoder=_with_points(mcfg.encoder, cfg.points, cfg.preset))
    if point_channels:
        mcfg = mcfg.with_(encoder=replace(mcfg.encoder, in_features=mcfg.encoder.in_features + point_channels))
    emb = text_embeddings(adj, glosses=cfg.node_text == "label+gloss") if get(cfg.model).text_embeddings else None
    get(cfg.model).load_class()  # imported before seeding: a first import may draw random numbers
    torch.manual_seed(seed)  # so that the weights depend on the seed only, not on what ran before
    return build_model(cfg.model, mcfg, adj, emb, seed=seed), mcfg


def _with_points(enc, n: int, preset: str):
    """The encoder configuration ``enc`` with ``n`` object points; a local crop keeps its share of them."""
    local = round(enc.local_points * n / enc.num_points) if enc.local_points else 0
    if enc.local_points and not 0 < local < n:
        raise RunError(f"{n} points leave no room for both the crop and the global points of preset {preset!r}")
    if enc.kind == "pointnet2" and enc.sa1.npoint is not None and n < enc.sa1.npoint:
        raise RunError(f"preset {preset!r} samples {enc.sa1.npoint} centroids: it needs at least that many points, got {n}")
    return replace(enc, num_points=n, local_points=local)


def save_checkpoint(path: str | Path, state: dict) -> None:
    """Write ``state`` (tensors, numbers, strings, dicts and lists of them) to ``path`` atomically."""
    from kg.files import atomic_open

    with atomic_open(path, "wb") as fh:
        torch.save(state, fh)


def load_checkpoint(path: str | Path) -> dict:
    """The state saved by :func:`save_checkpoint`, on the CPU; :class:`RunError` for a foreign or corrupt file."""
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a foreign or corrupt file
        raise RunError(f"{path}: not a readable tog checkpoint ({type(exc).__name__}: {str(exc).splitlines()[0]})") from None
