"""Probe evaluation: the scripted solver passes every probe, random mostly fails, intervals are sound."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from playroom_cli.main import main
from training.probe_eval import (
    PROBE_KINDS,
    ProbeJob,
    play_probe,
    play_probes,
    run_probes,
    summarise,
    wilson_interval,
)
from training.probe_funnel import STAGES


def test_wilson_interval_is_sane_at_the_edges():
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and 0.2 < high < 0.35
    low, high = wilson_interval(10, 10)
    assert 0.65 < low < 0.8 and high == pytest.approx(1.0)
    low, high = wilson_interval(5, 10)
    assert low < 0.5 < high


def test_scripted_solver_passes_every_probe_in_the_fixed_wording(capsys):
    argv = ["eval", "probes", "--solver", "scripted", "--episodes", "3", "--workers", "1", "--json"]
    assert main(argv) == 0
    run = json.loads(capsys.readouterr().out)
    assert run["wording"] == "fixed"
    for kind in PROBE_KINDS:
        assert run[kind]["success"] == 1.0, run["outcomes"][kind]
        assert [e["stage"] for e in run["outcomes"][kind]] == ["success"] * 3
        assert run[kind]["funnel"]["success"] == 3 and sum(run[kind]["funnel"].values()) == 3
    # A colour question's X is an object or furniture: whether it was seen can always be told.
    assert all(isinstance(e["saw_referent"], bool) for e in run["outcomes"]["colour"])


def test_the_table_names_the_wording_and_the_funnel_follows_it(capsys):
    assert main(["eval", "probes", "--solver", "scripted", "--tasks", "colour", "--episodes", "1"]) == 0
    out = capsys.readouterr().out
    assert "| **scripted (ours, fixed wording)** | 1.00" in out and "Human (paper)" in out
    assert "| task | episodes | no answer | wrong kind of word | wrong answer | success | saw X |" in out
    assert "| colour | 1 | 0 | 0 | 0 | 1 | 1/1 |" in out


def test_random_solver_stages_are_plausible():
    results = run_probes("random", episodes=2, seed=1, workers=1, progress=False)
    summary = summarise(results, "random")
    for r in results:
        assert r.stage in STAGES[r.kind] and (r.stage == "success") == r.success, r
        if r.stage == "never_saw":
            assert r.saw_referent is False
    assert not any(r.success for r in results if r.kind in ("lift", "position"))
    for row in summary["tasks"].values():
        assert sum(row["funnel"].values()) == row["episodes"] == 2
    # A question's stage agrees with the answer that was judged.
    for r in results:
        if r.kind in ("colour", "existence", "count"):
            assert (r.stage == "no_answer") == (r.answer == ""), r


@pytest.mark.parametrize("kind, index", [("existence", 0), ("colour", 1), ("count", 2), ("go", 0)])
def test_the_wordings_share_room_task_and_solver_and_varied_is_the_old_paraphrase(kind, index):
    from sim.phrasing import fixed_wording, render
    from sim.tasks import make_probe

    fixed, varied = (play_probe(ProbeJob(kind, index, 5, "random", wording=w)) for w in ("fixed", "varied"))
    # The random solver does not read: with the generator in step, everything but the words is the same.
    assert dataclasses.replace(varied, instruction=fixed.instruction) == fixed
    rng = np.random.default_rng([5, PROBE_KINDS.index(kind), index])
    _, task = make_probe(kind, rng)
    assert fixed.instruction == fixed_wording(task.instruction)
    assert varied.instruction == render(task.instruction, rng)  # what every run before `--wording` said


def test_an_unknown_wording_is_refused_by_name():
    with pytest.raises(ValueError, match="--wording 'paper'; allowed: fixed, varied"):
        ProbeJob("go", 0, 0, "scripted", wording="paper")
    with pytest.raises(ValueError, match="--wording 'paper'"):
        run_probes("scripted", episodes=1, seed=0, workers=1, progress=False, wording="paper")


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


def test_a_probe_worker_that_dies_is_an_error_not_a_wait(tiny_checkpoint):
    """A worker killed mid-run (as by the kernel's OOM killer) ends the run with an error naming what
    happened; a process pool that replaced the worker would have waited for its lost share forever."""
    import signal
    import threading
    import time

    import psutil

    from training.probe_eval import ProbeWorkerLost

    outcome = {}

    def probes():
        try:
            outcome["results"] = run_probes(
                tiny_checkpoint, episodes=4, seed=0, workers=2, kinds=["go"], progress=False
            )
        except Exception as exc:  # noqa: BLE001 - the test reads what it was
            outcome["error"] = exc

    runner = threading.Thread(target=probes, daemon=True)
    runner.start()
    me = psutil.Process()
    victim = None
    while victim is None and runner.is_alive():
        workers = [c for c in me.children() if "spawn_main" in " ".join(c.cmdline())]  # not the tracker
        if len(workers) == 2 and min(c.cpu_times().user for c in workers) > 1.0:  # both are playing
            victim = workers[0]
        time.sleep(0.1)
    assert victim is not None, f"the run ended before a worker could be killed: {outcome}"
    victim.send_signal(signal.SIGKILL)
    runner.join(timeout=300)  # a guard against the hang this test is about, not a timing assertion
    assert not runner.is_alive(), "the run waited for the dead worker's share"
    assert isinstance(outcome.get("error"), ProbeWorkerLost), outcome
    assert "died before finishing its share" in str(outcome["error"])
