"""The evaluation report: every section from real inputs, readable PNG charts, the numbers as JSON."""

from __future__ import annotations

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

from training.generate import GenerateConfig, generate
from training.probe_eval import ProbeResult, summarise
from training.report import ReportInputs, to_html, write_report


def _probe_json(tmp_path):
    results = [ProbeResult("lift", i, i % 2 == 0, 100, "success", "lift the duck", "") for i in range(4)]
    results += [ProbeResult("go", i, True, 50, "success", "go to the bed", "") for i in range(3)]
    summary = summarise(results, "scripted")
    path = tmp_path / "probes.json"
    path.write_text(json.dumps(summary["tasks"] | {"solver": "scripted", "seed": 0, "held_out": None}))
    return path


def _eval_model(tmp_path):
    from eval_model_testlib import synthetic_examples

    from training.evaluation.trainer import TrainEvalModelConfig, train

    out = tmp_path / "model"
    train(
        TrainEvalModelConfig(data=(), out=str(out), preset="tiny", steps=5, batch_size=8, threads=1),
        examples=synthetic_examples(16, 4, seed=0),
        progress=False,
    )
    synthetic_examples(12, 4, seed=1).save(tmp_path / "held.npz")
    return out, tmp_path / "held.npz"


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    root = tmp_path_factory.mktemp("sessions")
    generate(GenerateConfig(out=str(root), episodes=1, seed=7, prompts=("go",)), progress=False)
    return root


def test_report_has_every_section_and_chart(tmp_path, sessions):
    model, held = _eval_model(tmp_path)
    inputs = ReportInputs(
        out=str(tmp_path / "report"),
        probes=(str(_probe_json(tmp_path)),),
        sessions=str(sessions),
        eval_model=str(model),
        eval_data=(str(held),),
    )
    numbers = write_report(inputs)
    text = (tmp_path / "report" / "report.md").read_text()
    for heading in (
        "## Scripted probe tasks",
        "## Interactive evaluation",
        "## Setter metrics",
        "## Evaluation model",
    ):
        assert heading in text
    assert "| **scripted (ours)** | - | - | - | 1.00 [0.44, 1.00] | 0.50 [0.15, 0.85] | - |" in text
    assert "BGR·A (paper)" in text and "0.923" in text
    for key in ("probes_png", "sessions_png", "calibration_png", "agents_png"):
        image = cv2.imread(numbers["files"][key])
        assert image is not None and image.shape == (420, 900, 3) and image.std() > 5, key
    assert 0.0 <= numbers["eval_model_balanced_accuracy"] <= 1.0
    assert "eval_model_r2_across_agents" in numbers
    assert numbers["sessions"]["solvers"]  # the recorded episode was judged
    assert numbers["setter_metrics"]["episodes"] == 1
    assert (tmp_path / "report" / "report.html").read_text().count("<img") == 4
    json.dumps(numbers, allow_nan=False)  # strict JSON: NaN became null


def test_report_cli_prints_json_and_names_bad_input(tmp_path):
    probes = _probe_json(tmp_path)
    run = [sys.executable, "-m", "playroom_cli.main", "eval", "report", "--out", str(tmp_path / "r")]
    done = subprocess.run(
        [*run, "--probes", str(probes), "--json"], capture_output=True, text=True, check=True
    )
    numbers = json.loads(done.stdout)
    assert numbers["probes"]["scripted"]["lift"]["episodes"] == 4
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    failed = subprocess.run([*run, "--probes", str(bad)], capture_output=True, text=True)
    assert failed.returncode == 2 and "--probes" in failed.stderr


def test_html_renders_tables_headings_and_images():
    page = to_html("# T\n\n| a | b |\n|---|---|\n| **x** | 1 |\n\n![c](c.png)\n", "t")
    assert "<h1>T</h1>" in page and "<td><b>x</b></td>" in page and '<img alt="c" src="c.png">' in page
    assert np.char.count(page, "<tr>") == 2


def test_episodes_nothing_judged_go_to_the_evaluation_model_and_say_so(tmp_path):
    from training.evaluation.bundled import resolve
    from training.session_eval import evaluate_sessions, markdown_table

    root = tmp_path / "freestyle"  # people rate freestyle: no task check, no verdict
    generate(
        GenerateConfig(out=str(root), episodes=1, seed=3, prompts=("freestyle activity",), max_seconds=8.0),
        progress=False,
    )
    alone = evaluate_sessions(root)
    assert alone["unjudged_episodes"] == 1 and alone["solvers"] == {} and alone["eval_model"] is None
    model, _ = _eval_model(tmp_path)
    judged = evaluate_sessions(root, resolve(str(model)))
    assert judged["unjudged_episodes"] == 0 and judged["judged_by"]["evaluation model"] == 1
    (cells,) = judged["solvers"].values()
    assert cells["freestyle activity"]["episodes"] == 1 and cells["freestyle activity"]["by_model"] == 1
    assert judged["eval_model"]["dir"] == str(model) and "Evaluation model:" in markdown_table(judged)


def test_eval_model_names_auto_default_none_and_a_directory(tmp_path):
    from training.evaluation.bundled import has_bundled, resolve

    assert resolve("none") is None and resolve(None) is None
    assert resolve("auto") == (resolve("default") if has_bundled() else None)
    with pytest.raises(ValueError, match="--eval-model 'nowhere': no eval_model.json there; allowed: auto"):
        resolve("nowhere")
    if not has_bundled():
        with pytest.raises(ValueError, match="no evaluation model is bundled"):
            resolve("default")
