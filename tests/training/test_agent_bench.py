"""The benchmark's functions run and report positive numbers (timing goals live in the benchmark itself)."""

from __future__ import annotations

from training.agent import bench
from training.agent.configuration import TINY


def test_bench_functions_report_positive_numbers():
    assert bench.bc_frames_per_s(TINY, batch=2, length=2, steps=1) > 0
    assert bench.inference_ms_per_step(TINY, steps=2) > 0


def test_the_interactive_bench_times_one_room_and_batched_rooms():
    from training.rl.bench import run

    result = run(quick=True, preset="tiny", envs=2)
    assert result["interactive_actor_envs_batched"] == 2
    for key in ("actor_env_steps_per_s", "actor_env_steps_per_s_batched", "learner_samples_per_s"):
        assert result[key] > 0, key
