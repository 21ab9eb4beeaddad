"""The benchmark's functions run and report positive numbers (timing goals live in the benchmark itself)."""

from __future__ import annotations

from training.agent import bench
from training.agent.configuration import TINY


def test_bench_functions_report_positive_numbers():
    assert bench.bc_frames_per_s(TINY, batch=2, length=2, steps=1) > 0
    assert bench.inference_ms_per_step(TINY, steps=2) > 0
