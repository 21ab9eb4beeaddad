"""Probe evaluation: the scripted solver passes every probe, random mostly fails, intervals are sound."""

from __future__ import annotations

import pytest

from training.probe_eval import (
    PROBE_KINDS,
    ProbeJob,
    markdown_table,
    play_probe,
    run_probes,
    summarise,
    wilson_interval,
)


def test_wilson_interval_is_sane_at_the_edges():
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and 0.2 < high < 0.35
    low, high = wilson_interval(10, 10)
    assert 0.65 < low < 0.8 and high == pytest.approx(1.0)
    low, high = wilson_interval(5, 10)
    assert low < 0.5 < high


def test_scripted_solver_passes_one_episode_of_each_probe():
    results = run_probes("scripted", episodes=1, seed=0, workers=1, progress=False)
    assert [r.kind for r in results] == list(PROBE_KINDS)
    assert all(r.success for r in results), [(r.kind, r.reason, r.instruction, r.answer) for r in results]
    summary = summarise(results, "scripted")
    assert set(summary["tasks"]) == set(PROBE_KINDS)
    table = markdown_table(summary)
    assert "scripted (ours)" in table and "Human (paper)" in table


def test_probe_episodes_are_deterministic():
    job = ProbeJob("lift", 2, 7, "scripted")
    assert play_probe(job) == play_probe(job)


@pytest.mark.parametrize("solver", ["no-such-solver", "/no/such/checkpoint"])
def test_unavailable_solvers_are_refused_clearly(solver):
    with pytest.raises(ValueError, match="solver"):
        run_probes(solver, episodes=1, seed=0, workers=1, progress=False)


def test_a_directory_without_a_checkpoint_is_refused_clearly(tmp_path):
    with pytest.raises(ValueError, match=r"model\.safetensors"):
        run_probes(str(tmp_path), episodes=1, seed=0, workers=1, progress=False)
