"""`tools/bundle_eval_model.py`: what it copies, the provenance it writes, and what it refuses; the copy is
a model the sessions judge and the report read."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from tools_testlib import load_tool


def _tool():
    return load_tool("bundle_eval_model")


def _trained(tmp_path) -> Path:
    from eval_model_testlib import synthetic_examples

    from training.evaluation.trainer import TrainEvalModelConfig, score, train

    out = tmp_path / "model"
    train(
        TrainEvalModelConfig(data=(), out=str(out), preset="tiny", steps=5, batch_size=8, threads=1),
        examples=synthetic_examples(16, 4, seed=0),
        progress=False,
    )
    held = score(out, synthetic_examples(12, 4, seed=1))
    (out / "held_out_score.json").write_text(json.dumps(held | {"data": ["synthetic seed 1"]}))
    return out


def test_a_bundled_model_carries_its_held_out_score_and_provenance(tmp_path):
    from training.evaluation.bundled import Judge, resolve

    model = _trained(tmp_path)
    score = tmp_path / "score.json"
    score.write_text(json.dumps({"balanced_accuracy": 0.5, "episodes": 12, "probability": [0.1] * 12}))
    dest = tmp_path / "bundled"
    assert _tool().main([str(model), "--score", str(score), "--dest", str(dest)]) == 0
    provenance = json.loads((dest / "provenance.json").read_text())
    assert provenance["held_out"]["data"] == ["synthetic seed 1"] and provenance["members"] == 1
    assert provenance["score"] == {"balanced_accuracy": 0.5, "episodes": 12}  # probabilities left out
    assert len(provenance["weights_sha256"]) == 64 and provenance["size_mb"] < 50
    described = Judge(resolve(str(dest))).describe()
    assert (
        described["held_out_data"] == ["synthetic seed 1"]
        and 0 <= described["held_out_balanced_accuracy"] <= 1
    )


def test_a_model_without_a_held_out_score_or_over_the_size_limit_is_refused(tmp_path, capsys):
    tool = _tool()
    model = _trained(tmp_path)
    (model / "held_out_score.json").unlink()
    with pytest.raises(SystemExit):
        tool.main([str(model), "--dest", str(tmp_path / "x")])
    assert "no held_out_score.json; train it with --held-out" in capsys.readouterr().err
    model = _trained(tmp_path / "again")
    tool.MAX_MB = 1e-6
    with pytest.raises(SystemExit):
        tool.main([str(model), "--dest", str(tmp_path / "y")])
    assert "a bundled file is at most" in capsys.readouterr().err and not (tmp_path / "y").exists()
