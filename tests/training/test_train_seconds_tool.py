"""tools/train_seconds.py: seconds a run trained between two checkpoints (an equal-time arm's budget)."""

from __future__ import annotations

import json

import pytest
from tools_testlib import load_tool


def _run(tmp_path, seconds: dict[int, float]):
    for step, s in seconds.items():
        d = tmp_path / "checkpoints" / f"step_{step:08d}"
        d.mkdir(parents=True)
        (d / "trainer.json").write_text(json.dumps({"step": step, "train_seconds": s}))
    return tmp_path


def test_the_seconds_between_two_checkpoints_are_printed(tmp_path, capsys):
    tool = load_tool("train_seconds")
    run = _run(tmp_path, {7500: 6272.6, 12000: 9545.1}) / "checkpoints"
    assert tool.between(run / "step_00007500", run / "step_00012000") == pytest.approx(3272.5)
    assert tool.main([str(run / "step_00007500"), str(run / "step_00012000")]) == 0
    assert capsys.readouterr().out.strip() == "3272"


def test_a_missing_checkpoint_or_the_wrong_order_is_refused_by_name(tmp_path, capsys):
    tool = load_tool("train_seconds")
    run = _run(tmp_path, {7500: 6000.0, 8000: 6400.0}) / "checkpoints"
    with pytest.raises(ValueError, match="step_00007500 trained 400 s less than .*step_00008000"):
        tool.between(run / "step_00008000", run / "step_00007500")
    assert tool.main([str(run / "step_00007500"), str(run / "step_00012000")]) == 1
    assert "step_00012000/trainer.json: no train_seconds to read" in capsys.readouterr().err
