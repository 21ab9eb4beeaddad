"""Probe evaluation: the scripted solver passes every probe, random mostly fails, intervals are sound."""

from __future__ import annotations

import pytest

from training.probe_eval import (
    PROBE_KINDS,
    ProbeJob,
    markdown_table,
    play_probe,
    play_probes,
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


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    import torch

    from training.agent.configuration import TINY
    from training.agent.modeling import Agent
    from training.agent.policy import save_agent

    torch.manual_seed(0)
    agent = Agent(TINY)
    with torch.no_grad():  # it talks nearly every step, so it answers (wrongly) soon after each question
        agent.heads.lang_noop[-1].bias.copy_(torch.tensor([-1.5, 1.5]))
    directory = tmp_path_factory.mktemp("tiny")
    save_agent(agent, directory)
    return str(directory)


def test_batched_probe_episodes_play_as_each_would_alone(tiny_checkpoint):
    """A trained solver batched over episodes (refilling finished slots) gives each episode's own result."""
    jobs = [
        ProbeJob(kind, i, 0, tiny_checkpoint)
        for kind, i in [("existence", 0), ("existence", 1), ("count", 2)]
    ]
    alone = [play_probe(job) for job in jobs]
    seen = []
    assert play_probes(jobs, batch=2, on_result=seen.append) == alone
    assert sorted(seen, key=lambda r: (r.kind, r.index)) == sorted(alone, key=lambda r: (r.kind, r.index))
    with pytest.raises(ValueError, match="--batch 0"):
        play_probes(jobs, batch=0)


def test_probe_workers_report_the_same_results(tiny_checkpoint):
    results = run_probes(tiny_checkpoint, episodes=2, seed=0, workers=2, kinds=["existence"], progress=False)
    assert results == [play_probe(ProbeJob("existence", i, 0, tiny_checkpoint)) for i in range(2)]
