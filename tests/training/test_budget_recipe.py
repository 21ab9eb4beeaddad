"""`tools/budget_recipe.py`: how the budget is split between generating and training, what the training run
is given, and how every phase resumes. The commands it runs (`playroom generate`, `train`, `eval probes`,
`bundle_policy.py`) have their own tests; here a recorder stands in for them and writes what each leaves."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from tools_testlib import load_tool


def _tool():
    return load_tool("budget_recipe")


class Clock:
    """A monotonic clock that each generate round moves on by `round_s`."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def _fake_commands(tool, monkeypatch, out: Path, clock: Clock, round_s: float, trained_s: float = 500.0):
    calls: list[list[str]] = []

    def fake_run(command, stdout=None, env=None):
        calls.append(command)
        verb = command[1] if len(command) > 1 else ""
        if verb == "generate":
            clock.now += round_s
        elif verb == "train":
            run_dir = out / "run"
            step = run_dir / "checkpoints" / "step_00000120"
            step.mkdir(parents=True, exist_ok=True)
            (step / "trainer.json").write_text(
                json.dumps({"step": 120, "train_seconds": trained_s, "precision": "bf16"})
            )
            (run_dir / "checkpoints" / "last").write_text("step_00000120")
            (run_dir / "train_config.json").write_text(
                json.dumps({"train": {"batch_size": 8, "unroll": 50, "device": "auto"}})
            )
        elif verb == "eval":
            rates = {k: {"success": 0.25, "episodes": 20} for k in ("colour", "go")}
            stdout.write(json.dumps(rates))

    monkeypatch.setattr(tool, "_run", fake_run)
    monkeypatch.setattr(tool.os, "cpu_count", lambda: 4)
    return calls


def _args(tool, out: Path, *extra: str):
    return tool.parser().parse_args(["--minutes", "10", "--out", str(out), "--probe-seeds", "1", "2", *extra])


def test_rounds_go_on_while_the_share_holds_one_more_like_the_last():
    tool = _tool()
    assert tool.rounds_to_play(0.0, 100.0, None)  # the first always: training needs data
    assert tool.rounds_to_play(60.0, 100.0, 40.0)
    assert not tool.rounds_to_play(61.0, 100.0, 40.0)


def test_a_run_generates_in_rounds_of_a_session_a_core_then_trains_on_the_rest_and_bundles(
    tmp_path, monkeypatch
):
    tool = _tool()
    clock = Clock()
    calls = _fake_commands(tool, monkeypatch, tmp_path, clock, round_s=70.0)
    monkeypatch.setattr(tool.time, "monotonic", clock)
    args = _args(tool, tmp_path, "--set", "batch_size=16")
    state = tool.run(args)
    generates = [c for c in calls if c[1] == "generate"]
    # 10 minutes x 0.3 = 180 s of generating: rounds at 0 and 70 s; a third (140 + 70 > 180) does not start
    assert [c[c.index("--episodes") + 1] for c in generates] == ["100", "200"]
    assert all(c[c.index("--workers") + 1] == "4" and "word" in c for c in generates)
    assert state["generate"]["episodes"] == 200 and state["generate"]["spent_s"] == pytest.approx(140.0)
    overlay = yaml.safe_load((tmp_path / "train.yaml").read_text())
    assert len(overlay["data"]) == 8 and overlay["data"][-1].endswith("session-0007")
    assert overlay["time_budget_s"] == pytest.approx(600.0 - 140.0)
    assert overlay["batch_size"] == 16 and overlay["precision"] == "auto"
    probes = [c for c in calls if c[1] == "eval"]
    assert [c[c.index("--seed") + 1] for c in probes] == ["1", "2"]
    bundle = next(c for c in calls if c[1].endswith("bundle_policy.py"))
    assert bundle[bundle.index("--dest") + 1] == str(tmp_path / "policy")
    assert state["result"]["frames"] == 120 * 8 * 50 and state["result"]["probes"]["1"]["go"] == 0.25
    assert json.loads((tmp_path / "budget.json").read_text())["train"]["done"]


def test_a_second_call_resumes_each_phase_where_the_first_stopped(tmp_path, monkeypatch):
    tool = _tool()
    clock = Clock()
    calls = _fake_commands(tool, monkeypatch, tmp_path, clock, round_s=70.0, trained_s=100.0)
    monkeypatch.setattr(tool.time, "monotonic", clock)
    args = _args(tool, tmp_path)
    # The first call was cut off after one round and part of the training: budget.json says so, a
    # checkpoint is there.
    tool._save(
        tmp_path,
        {
            "asked": {"minutes": 10.0, "generate_share": 0.3, "seed": 61},
            "generate": {"spent_s": 70.0, "episodes": 100, "rounds": [{"episodes": 100, "seconds": 70.0}]},
        },
    )
    tool.run(args)
    generates = [c for c in calls if c[1] == "generate"]
    assert [c[c.index("--episodes") + 1] for c in generates] == ["200"]  # one more round, not the first again
    calls.clear()
    state = json.loads((tmp_path / "budget.json").read_text())
    state["train"]["done"] = False  # as if training had been interrupted after its checkpoint
    tool._save(tmp_path, state)
    for probe in tmp_path.glob("probes_s*.json"):
        probe.unlink()
    tool.run(args)
    assert not [c for c in calls if c[1] == "generate"]
    assert ["--resume", str(tmp_path / "run")] == next(c for c in calls if c[1] == "train")[2:]


def test_another_budget_in_the_same_directory_and_bad_arguments_are_refused(tmp_path, monkeypatch):
    tool = _tool()
    clock = Clock()
    _fake_commands(tool, monkeypatch, tmp_path, clock, round_s=70.0)
    monkeypatch.setattr(tool.time, "monotonic", clock)
    tool.run(_args(tool, tmp_path))
    with pytest.raises(SystemExit, match="holds a run of"):
        tool.run(_args(tool, tmp_path, "--seed", "5"))
    with pytest.raises(SystemExit, match="need KEY=VALUE"):
        tool.parse_sets(["batch_size"])
    with pytest.raises(SystemExit, match=r"set by this tool"):
        tool.parse_sets(["steps=5"])
    with pytest.raises(SystemExit, match="generate-share"):
        tool.run(_args(tool, tmp_path / "other", "--generate-share", "1.5"))
