"""bench/bench_model.py's `fast` case runs on the model as it is (it once fed the `fast` model inputs
without the support features and failed; nothing but `make bench` ran it)."""
from __future__ import annotations

from pathlib import Path

import torch

from tests.helpers import load_script

ROOT = Path(__file__).resolve().parents[2]


def test_fast_case_feeds_the_fast_model_what_it_reads():
    bench = load_script(ROOT / "bench" / "bench_model.py")
    adj = bench.graph()
    threads = torch.get_num_threads()
    res = bench.bench_fast(adj, b=4, reps=1)
    assert torch.get_num_threads() == threads  # restored
    for key in ("local_shape_6000_points_ms", "encode_batch_ms", "forward_ms", "train_step_ms"):
        best, median = res[key]
        assert 0 < best <= median
    assert res["train_grasps_per_s_median"] > 0


def test_bf16_case_times_both_arithmetics_on_the_fast_model():
    bench = load_script(ROOT / "bench" / "bench_model.py")
    threads = torch.get_num_threads()
    res = bench.bench_bf16(bench.graph(), b=4, reps=1)
    assert torch.get_num_threads() == threads  # restored
    for key in ("fp32_step_ms", "bf16_step_ms"):
        best, median = res[key]
        assert 0 < best <= median
    assert res["fp32_over_bf16_median"] > 0 and isinstance(res["native"], bool)


def test_points_case_times_both_point_counts_and_both_optimisers():
    bench = load_script(ROOT / "bench" / "bench_model.py")
    threads = torch.get_num_threads()
    res = bench.bench_points(bench.graph(), b=4, tasks=2, reps=1)
    assert torch.get_num_threads() == threads  # restored
    for key in ("step_256_points_ms", "step_128_points_ms", "adam_fused_ms", "adam_per_tensor_ms"):
        best, median = res[key]
        assert 0 < best <= median
    assert res["256_over_128_median"] > 0 and res["precision"] in ("fp32", "bf16")
