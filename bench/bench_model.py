"""Speed of GCNGrasp on this machine (issue 6): throughput, share of peak, 50-grasp scoring, GCN batching,
the `fast` recipe, torch.compile and bfloat16 training steps on it and the probe's features (issue 14/16).

    .venv/bin/python bench/bench_model.py [--json out.json] [--quick] [--no-compile]

Everything is a median of a few repeats; the dense fp32 GEMM peak is measured in the same run
(interleaved) so shares stay meaningful on a machine shared with other jobs.  Encoder FLOPs are
counted analytically (pointnet2.encoder_flops): "executed" = what the code runs (first-layer
rewrite), "textbook" = the ~8 GFLOP/grasp of a plain PointNet++ at the paper's size.
About 2 minutes on 2 idle cores (much longer when other jobs share them: see load_average_*).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kg.adjacency import Adjacency  # noqa: E402
from grasp.model import GCNGrasp, GCNGraspConfig, KnowledgeGCN, adjacency_matrix, encode, replicated_forward  # noqa: E402
from grasp.model.pointnet2 import ball_query, encoder_flops, farthest_point_sample, gather_points  # noqa: E402


def median_time(fn, reps: int = 3, warmup: int = 1) -> float:
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def best_and_median(fn, reps: int = 5) -> tuple[float, float]:
    """(min, median) milliseconds over ``reps`` runs after one warm-up."""
    fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append((time.perf_counter() - t) * 1e3)
    return min(ts), statistics.median(ts)


def gemm_peak(n: int = 2048, reps: int = 5) -> float:
    a, b = torch.randn(n, n), torch.randn(n, n)
    return 2 * n ** 3 / median_time(lambda: a @ b, reps) / 1e9


_A, _B = torch.randn(1024, 1024), torch.randn(1024, 1024)


def _probe() -> float:
    """GFLOP/s of one 1024^3 GEMM (~25 ms): what the machine gives us right now."""
    t = time.perf_counter()
    _A @ _B
    return 2 * 1024 ** 3 / (time.perf_counter() - t) / 1e9


def timed_with_peak(fn, reps: int = 3, flops: float = 0.0, warmup: bool = True) -> dict:
    """Median / min seconds of ``fn`` and its share of the GEMM rate probed just before and after
    each repeat (so that a neighbour's load hits both alike)."""
    if warmup:
        fn()
    ts, shares, peaks = [], [], []
    for _ in range(reps):
        p0 = _probe()
        t = time.perf_counter()
        fn()
        dt = time.perf_counter() - t
        peak = (p0 + _probe()) / 2
        ts.append(dt)
        peaks.append(peak)
        shares.append(flops / dt / 1e9 / peak)
    return {"median_s": statistics.median(ts), "min_s": min(ts), "probe_gflops": statistics.median(peaks),
            "share_of_probe": statistics.median(shares)}


def synthetic_graph(v_class=75, v_task=56, v_concept=24, v_inst=190, used_for=693, seed=0) -> Adjacency:
    """A graph of the paper's size (345 nodes, 989 edges) when the knowledge layer is absent."""
    rng = np.random.default_rng(seed)
    types = [0] * v_class + [1] * v_concept + [2] * v_task + [3] * v_inst
    names = tuple(f"n{i}" for i in range(len(types)))
    cls, con = np.arange(v_class), v_class + np.arange(v_concept)
    task, inst = v_class + v_concept + np.arange(v_task), v_class + v_concept + v_task + np.arange(v_inst)
    pairs = {(int(rng.choice(cls)), int(rng.choice(task))) for _ in range(5 * used_for)}
    uf = np.array(sorted(pairs)[:used_for]).T
    isa = np.stack([rng.choice(np.r_[cls, con[1:]], 106), rng.choice(con, 106)])
    io = np.stack([inst, rng.choice(cls, v_inst)])
    ei = np.concatenate([isa, uf, io], axis=1).astype(np.int64)
    et = np.r_[np.zeros(isa.shape[1]), np.ones(uf.shape[1]), np.full(v_inst, 2)].astype(np.int64)
    return Adjacency(names, names, np.array(types), ei, et, np.ones(ei.shape[1]), "synthetic-paper-size")


def graph() -> Adjacency:
    try:
        import kg

        a = kg.open().adjacency("tasks+wordnet")
        if a.num_nodes >= 100:
            return a
    except Exception:  # the knowledge layer is optional here
        pass
    return synthetic_graph()


def make_points(b: int, n: int, seed: int = 0) -> torch.Tensor:
    rng = np.random.default_rng(seed)
    cloud = rng.normal(size=(6000, 3)) * [0.08, 0.03, 0.03]
    grasps = np.tile(np.eye(4), (b, 1, 1))
    grasps[:, :3, 3] = rng.normal(size=(b, 3)) * 0.03
    return encode(cloud, grasps, n, seed=0).points


def bench_preset(name: str, cfg: GCNGraspConfig, adj: Adjacency, b_fwd: int, b_train: int, reps: int) -> dict:
    torch.manual_seed(0)
    D = 384
    model = GCNGrasp(cfg, adj, torch.randn(adj.num_nodes, D))
    n = cfg.encoder.num_points
    tasks = [adj.index(x) for x in adj.nodes_of_type("task")]
    classes = [adj.index(x) for x in adj.nodes_of_type("class")]
    fl_exec = encoder_flops(cfg.encoder, D, precompute=True)
    fl_book = encoder_flops(cfg.encoder, D, precompute=False)
    out = {"preset": name, "gflop_per_grasp_executed": fl_exec / 1e9, "gflop_per_grasp_textbook": fl_book / 1e9}

    pts = make_points(b_fwd, n)
    t_idx = torch.tensor([tasks[i % len(tasks)] for i in range(b_fwd)])
    c_idx = torch.tensor([classes[i % len(classes)] for i in range(b_fwd)])
    model.eval()
    with torch.inference_mode():
        peak = gemm_peak()
        enc = timed_with_peak(lambda: model.encoder(pts), reps, fl_exec * b_fwd)
        fwd = timed_with_peak(lambda: model(pts, t_idx, c_idx), reps, fl_exec * b_fwd)
        # where the encoder's time goes: FPS + ball query (no FLOPs counted) vs the rest
        xyz = pts[..., :3].contiguous()
        s1, s2 = cfg.encoder.sa1, cfg.encoder.sa2
        t_fps = median_time(lambda: farthest_point_sample(xyz, s1.npoint), reps)
        c1 = gather_points(xyz, farthest_point_sample(xyz, s1.npoint))
        t_bq = median_time(lambda: ball_query(xyz, c1, s1.radii, s1.nsample), reps)
        c2 = c1[:, : s2.npoint]
        t_fps2 = median_time(lambda: farthest_point_sample(c1, s2.npoint), reps)
        t_bq2 = median_time(lambda: ball_query(c1, c2, s2.radii, s2.nsample), reps)
    t_enc = enc["median_s"]
    out.update({
        "gemm_peak_gflops_2048": peak,
        "forward_batch": b_fwd,
        "encoder_forward_s": enc,
        "full_forward_s": fwd,
        "forward_grasps_per_s_median": b_fwd / fwd["median_s"],
        "forward_grasps_per_s_best": b_fwd / fwd["min_s"],
        "encoder_gflops_executed_best": fl_exec * b_fwd / enc["min_s"] / 1e9,
        "encoder_share_of_probe_executed": enc["share_of_probe"],
        "encoder_share_of_probe_textbook_equiv": enc["share_of_probe"] * fl_book / fl_exec,
        "fps_s": t_fps + t_fps2,
        "ball_query_s": t_bq + t_bq2,
    })
    out["sampling_grouping_share_of_encoder"] = (t_fps + t_fps2 + t_bq + t_bq2) / t_enc

    # training step: forward + backward + Adam, BN in batch mode
    model.train()
    opt = model.optimizer()
    pts_t = make_points(b_train, n, seed=1)
    labels = (torch.arange(b_train) % 2).float()
    tt, ct = t_idx[:b_train].repeat(b_train)[:b_train], c_idx[:b_train].repeat(b_train)[:b_train]

    def step():
        loss = model.loss(model(pts_t, tt, ct), labels)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    tr = timed_with_peak(step, reps, 3 * fl_exec * b_train)  # backward ~ 2x forward FLOPs
    out.update({"train_batch": b_train, "train_step_s": tr,
                "train_grasps_per_s_median": b_train / tr["median_s"],
                "train_grasps_per_s_best": b_train / tr["min_s"],
                "train_share_of_probe_executed_3x": tr["share_of_probe"]})

    # scoring 50 candidate grasps of one object (the robot use)
    model.eval()
    rng = np.random.default_rng(2)
    cloud = rng.normal(size=(8000, 3)) * [0.08, 0.03, 0.03]
    grasps = np.tile(np.eye(4), (50, 1, 1))
    grasps[:, :3, 3] = rng.normal(size=(50, 3)) * 0.03
    task, cls = adj.names[tasks[0]], adj.names[classes[0]]
    sc = timed_with_peak(lambda: model.score(cloud, grasps, task, cls), reps=2 if name == "paper" else 3,
                         flops=50 * fl_exec, warmup=name != "paper")  # the paper model is warm already
    out["score50"] = sc
    return out


def bench_gcn(adj: Adjacency, batches=(16, 64), reps: int = 3) -> list[dict]:
    torch.manual_seed(0)
    D, K, L = 384, 128, 6
    a = adjacency_matrix(adj)
    tasks = [adj.index(x) for x in adj.nodes_of_type("task")]
    classes = [adj.index(x) for x in adj.nodes_of_type("class")]
    x = torch.randn(adj.num_nodes, D)
    rows = []
    for sparse, bs in ((True, batches), (False, batches[:1])):
        gcn = KnowledgeGCN(a, D + 1, K, L, sparse=sparse)
        for b in bs:
            g = torch.randn(b, D, requires_grad=True)
            t = torch.tensor([tasks[i % len(tasks)] for i in range(b)])
            c = torch.tensor([classes[(7 * i) % len(classes)] for i in range(b)])
            with torch.inference_mode():
                tf = best_and_median(lambda: gcn(x, g, t, c), reps)
                tr = best_and_median(lambda: replicated_forward(gcn, x, g, t, c), reps)
            tfb = best_and_median(lambda: gcn(x, g, t, c).sum().backward(), reps)
            trb = best_and_median(lambda: replicated_forward(gcn, x, g, t, c).sum().backward(), reps)
            rows.append({"propagation": "sparse" if sparse else "dense", "batch": b, "nodes": adj.num_nodes,
                         "batched_fwd_ms": tf, "replicated_fwd_ms": tr, "speedup_fwd_best": tr[0] / tf[0],
                         "batched_fwd_bwd_ms": tfb, "replicated_fwd_bwd_ms": trb,
                         "speedup_fwd_bwd_best": trb[0] / tfb[0]})
    return rows


def _fast_case(adj: Adjacency, b: int):
    """The `fast` recipe's configuration and a synthetic case of ``b`` grasps on one elongated
    6000-point cloud: ``(cfg, cloud (6000, 3), grasps (b, 4, 4) float64, task_idx (b,), class_idx (b,))``."""
    cfg = GCNGraspConfig.fast()
    rng = np.random.default_rng(0)
    cloud = torch.as_tensor(rng.normal(size=(6000, 3)) * [0.08, 0.03, 0.03], dtype=torch.float32)
    grasps = np.tile(np.eye(4), (b, 1, 1))
    grasps[:, :3, 3] = rng.normal(size=(b, 3)) * 0.03
    tasks = [adj.index(x) for x in adj.nodes_of_type("task")]
    classes = [adj.index(x) for x in adj.nodes_of_type("class")]
    t = torch.tensor([tasks[i % len(tasks)] for i in range(b)])
    c = torch.tensor([classes[i % len(classes)] for i in range(b)])
    return cfg, cloud, grasps, t, c


def bench_fast(adj: Adjacency, b: int = 32, reps: int = 5) -> dict:
    """The `fast` recipe (gripper-frame PointNet + FiLM): the cloud's local shape descriptors, the
    encoding of ``b`` grasps with them and the support features (what the model reads), forward and
    training step, one thread (as runs train), and the probe's features of 50 grasps."""
    from grasp.model.base import model_inputs
    from grasp.model.local_shape import local_shape
    from grasp.model.probe import object_features

    cfg, cloud, grasps, t, c = _fast_case(adj, b)
    g = torch.as_tensor(grasps, dtype=torch.float32)
    torch.manual_seed(0)
    model = GCNGrasp(cfg, adj, torch.randn(adj.num_nodes, 384))
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        shape_ms = best_and_median(lambda: local_shape(cloud), reps)  # once per cloud (a trainer caches it)
        enc_ms = best_and_median(lambda: model_inputs(cfg, cloud, g, seed=0), reps)  # the b grasps in one call, as GraspModel.score
        pts = model_inputs(cfg, cloud, g, seed=0)  # (b, n, C): the encoder's points and the support features
        model.eval()
        with torch.inference_mode():
            fwd_ms = best_and_median(lambda: model(pts, t, c), reps)
        model.train()
        opt = model.optimizer()
        labels = (torch.arange(b) % 2).float()

        def step():
            loss = model.loss(model(pts, t, c), labels)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()

        step_ms = best_and_median(step, reps)
    finally:
        torch.set_num_threads(before)
    feat_ms = best_and_median(lambda: object_features(cloud.numpy(), grasps[:1].repeat(50, 0)), reps)
    return {"preset": "fast", "batch": b, "threads": 1, "local_shape_6000_points_ms": shape_ms,
            "encode_batch_ms": enc_ms, "forward_ms": fwd_ms,
            "train_step_ms": step_ms, "train_grasps_per_s_median": b / (step_ms[1] / 1e3),
            "probe_features_50_grasps_ms": feat_ms}


def bench_compile(adj: Adjacency, b: int = 32, reps: int = 7) -> dict:
    """``torch.compile`` (inductor) on the `fast` recipe's training step, one thread as runs train:
    the encoder compiled, and the whole model, each against an eager copy with the same weights
    and inputs, repeats alternating so that a neighbour's load hits both alike. ``compile_s`` is
    the first step's time (tracing and code generation) less an eager step."""
    from grasp.model.base import model_inputs

    cfg, cloud, grasps, t, c = _fast_case(adj, b)
    pts = model_inputs(cfg, cloud, torch.as_tensor(grasps, dtype=torch.float32), seed=0)  # (b, n, C)
    labels = (torch.arange(b) % 2).float()
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    out = {"preset": "fast", "batch": b, "threads": 1, "torch": torch.__version__}
    try:
        for what in ("encoder", "model"):
            torch.manual_seed(0)
            emb = torch.randn(adj.num_nodes, 384)
            models = {k: GCNGrasp(cfg, adj, emb) for k in ("eager", "compiled")}
            models["compiled"].load_state_dict(models["eager"].state_dict())
            if what == "encoder":
                models["compiled"].encoder = torch.compile(models["compiled"].encoder, dynamic=False)
            else:
                models["compiled"] = torch.compile(models["compiled"], dynamic=False)
            steps = {}
            for k, m in models.items():
                m.train()
                opt = m.optimizer()

                def step(m=m, opt=opt):
                    loss = m.loss(m(pts, t, c), labels)
                    opt.zero_grad(set_to_none=True)
                    loss.backward()
                    opt.step()

                steps[k] = step
            first = {}
            try:
                for k in ("eager", "compiled"):
                    t0 = time.perf_counter()
                    steps[k]()
                    first[k] = time.perf_counter() - t0
            except Exception as exc:  # inductor needs a C++ compiler, which a bare machine may lack
                out[what] = {"error": f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc).strip() else ''}"}
                continue
            ms = {"eager": [], "compiled": []}
            for _ in range(reps):
                for k in ("eager", "compiled"):
                    t0 = time.perf_counter()
                    steps[k]()
                    ms[k].append((time.perf_counter() - t0) * 1e3)
            med = {k: statistics.median(v) for k, v in ms.items()}
            out[what] = {"eager_step_ms": (min(ms["eager"]), med["eager"]),
                         "compiled_step_ms": (min(ms["compiled"]), med["compiled"]),
                         "compiled_over_eager_median": med["compiled"] / med["eager"],
                         "compile_s": first["compiled"] - med["eager"] / 1e3}
    finally:
        torch.set_num_threads(before)
    return out


def bench_bf16(adj: Adjacency, b: int = 32, reps: int = 15) -> dict:
    """The `fast` recipe's training step in fp32 and under bfloat16 autocast (``RunConfig.precision``,
    as ``grasp.experiments.train`` runs it: forward under autocast, the loss in fp32), two models
    with the same weights, repeats alternating, one thread; ``native``: whether the CPU has
    AVX512-BF16 or AMX (else bf16 is emulated)."""
    from grasp.model.base import model_inputs
    from grasp.experiments.study import study_precision

    cfg, cloud, grasps, t, c = _fast_case(adj, b)
    pts = model_inputs(cfg, cloud, torch.as_tensor(grasps, dtype=torch.float32), seed=0)  # (b, n, C)
    labels = (torch.arange(b) % 2).float()
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        torch.manual_seed(0)
        emb = torch.randn(adj.num_nodes, 384)
        steps, ms = {}, {"fp32": [], "bf16": []}
        for k in ms:
            m = GCNGrasp(cfg, adj, emb)
            m.train()
            opt = m.optimizer()

            def step(m=m, opt=opt, bf16=k == "bf16"):
                with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                    logits = m(pts, t, c)
                loss = m.loss(logits.float(), labels)
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()

            steps[k] = step
            for _ in range(3):  # warm-up (oneDNN picks its kernels on the first calls)
                step()
        for _ in range(reps):
            for k, step in steps.items():
                t0 = time.perf_counter()
                step()
                ms[k].append((time.perf_counter() - t0) * 1e3)
    finally:
        torch.set_num_threads(before)
    med = {k: statistics.median(v) for k, v in ms.items()}
    return {"preset": "fast", "batch": b, "threads": 1, "native": study_precision() == "bf16",
            "fp32_step_ms": (min(ms["fp32"]), med["fp32"]), "bf16_step_ms": (min(ms["bf16"]), med["bf16"]),
            "fp32_over_bf16_median": med["fp32"] / med["bf16"]}


def bench_points(adj: Adjacency, b: int = 32, tasks: int = 8, reps: int = 15) -> dict:
    """The study's training step of the `fast` recipe (bf16 autocast where the CPU has it natively,
    else fp32; ``b`` grasps judged for ``tasks`` tasks each, as a batch of the procedural data
    holds) with the preset's 256 object points and the study's 128 (``RunConfig.points``), repeats
    alternating, one thread; and one step of the fused Adam (``GraspModel.optimizer``) against
    the per-tensor loop on the same weights and gradients."""
    from dataclasses import replace

    from grasp.experiments.study import study_precision
    from grasp.model.base import model_inputs

    cfg0, cloud, grasps, t, c = _fast_case(adj, b)
    group = torch.arange(b).repeat_interleave(tasks)  # (b * tasks,) grasp of each pair
    tt, cc = t.repeat_interleave(tasks), c.repeat_interleave(tasks)
    labels = (torch.arange(b * tasks) % 2).float()
    bf16 = study_precision() == "bf16"
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        torch.manual_seed(0)
        emb = torch.randn(adj.num_nodes, 384)
        steps, ms = {}, {}
        for n in (256, 128):
            e = cfg0.encoder
            cfg = cfg0.with_(encoder=replace(e, num_points=n, local_points=e.local_points * n // e.num_points))
            pts = model_inputs(cfg, cloud, torch.as_tensor(grasps, dtype=torch.float32), seed=0)  # (b, n', C)
            m = GCNGrasp(cfg, adj, emb)
            m.train()
            opt = m.optimizer()

            def step(m=m, opt=opt, pts=pts):
                with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                    logits = m.forward_grouped(pts, group, tt, cc)
                loss = m.loss(logits.float(), labels)
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()

            steps[n], ms[n] = step, []
            for _ in range(3):  # warm-up
                step()
        for _ in range(reps):
            for n, step in steps.items():
                t0 = time.perf_counter()
                step()
                ms[n].append((time.perf_counter() - t0) * 1e3)
        params = [p for p in m.parameters() if p.requires_grad]
        adam = {"fused": m.optimizer(), "per_tensor": torch.optim.Adam(params, lr=m.cfg.lr)}
        adam_ms = {k: [] for k in adam}
        for _ in range(reps):
            for k, opt in adam.items():
                t0 = time.perf_counter()
                opt.step()
                adam_ms[k].append((time.perf_counter() - t0) * 1e3)
    finally:
        torch.set_num_threads(before)
    med = {n: statistics.median(v) for n, v in ms.items()}
    amed = {k: statistics.median(v) for k, v in adam_ms.items()}
    return {"preset": "fast", "batch": b, "tasks_per_grasp": tasks, "threads": 1, "precision": "bf16" if bf16 else "fp32",
            "step_256_points_ms": (min(ms[256]), med[256]), "step_128_points_ms": (min(ms[128]), med[128]),
            "256_over_128_median": med[256] / med[128],
            "adam_fused_ms": (min(adam_ms["fused"]), amed["fused"]),
            "adam_per_tensor_ms": (min(adam_ms["per_tensor"]), amed["per_tensor"])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="also write the figures here")
    ap.add_argument("--quick", action="store_true", help="without the paper preset (about 30 s)")
    ap.add_argument("--no-compile", action="store_true", help="skip torch.compile of the fast recipe (about 1-2 min)")
    args = ap.parse_args()
    t0 = time.time()
    adj = graph()
    res = {"machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                      f"torch {torch.__version__}, {torch.get_num_threads()} threads",
           "load_average_start": os.getloadavg(), "graph": f"{adj.variant} ({adj.num_nodes} nodes, {adj.num_edges} edges)"}
    try:
        with open("/proc/cpuinfo") as f:
            res["cpu"] = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    res["gcn_graph"] = "synthetic, paper size (345 nodes, 989 edges)"
    res["gcn"] = bench_gcn(synthetic_graph())
    res["cpu_preset"] = bench_preset("cpu", GCNGraspConfig.cpu(), adj, b_fwd=16, b_train=16, reps=3)
    res["fast_preset"] = bench_fast(adj)
    res["fast_bf16"] = bench_bf16(adj)
    res["fast_points"] = bench_points(adj)
    if not args.no_compile:
        res["fast_compiled"] = bench_compile(adj)
    if not args.quick:
        res["paper_preset"] = bench_preset("paper", GCNGraspConfig.paper(), adj, b_fwd=4, b_train=4, reps=2)
    res["load_average_end"] = os.getloadavg()
    res["wall_s"] = time.time() - t0
    text = json.dumps(res, indent=1, default=float)
    print(text)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text)


if __name__ == "__main__":
    main()
