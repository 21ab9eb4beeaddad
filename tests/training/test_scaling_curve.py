"""`tools/scaling_curve.py`: a point's pooled probe success over its probe seeds, its frames, the chart,
and the demonstration counts it accepts."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import pytest
from tools_testlib import load_tool


def _tool():
    return load_tool("scaling_curve")


def _probes(path: Path, counts: list[int]) -> None:
    """A probe file whose task k has counts[k] wins of 20."""
    probes = {k: {"success": w / 20, "episodes": 20} for k, w in zip(_tool().KINDS, counts, strict=True)}
    path.write_text(json.dumps({**probes, "outcomes": {}}))


def _point(out: Path, demos: int, wins: dict[int, list[int]], step: int = 40) -> None:
    """A point's directory as `run` leaves it: its run's config and last checkpoint, and probe files
    whose task k has wins[seed][k] of 20."""
    run = out / f"n{demos:06d}" / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "checkpoints" / "last").write_text(f"step_{step:08d}")
    (run / "train_config.json").write_text(
        json.dumps({"agent": {}, "train": {"batch_size": 8, "unroll": 50}})
    )
    for seed, counts in wins.items():
        _probes(run.parent / f"probes_s{seed}.json", counts)


def test_points_pool_every_task_over_every_probe_seed_and_are_drawn(tmp_path):
    tool = _tool()
    _point(tmp_path, 100, {1: [0, 4, 2, 10, 0, 0], 2: [2, 8, 2, 12, 2, 0]})
    _point(tmp_path, 50, {1: [0, 2, 2, 6, 0, 0]}, step=30)
    tool.plot(type("Args", (), {"out": str(tmp_path)}))
    result = json.loads((tmp_path / "scaling.json").read_text())
    small, large = result["points"]
    assert (small["demos"], large["demos"]) == (50, 100)
    assert large["pooled"] == pytest.approx(42 / 240, abs=1e-4) and large["episodes"] == 240
    assert large["tasks"]["go"] == pytest.approx(22 / 40) and large["probe_seeds"] == [1, 2]
    assert large["ci95"][0] < large["pooled"] < large["ci95"][1]
    assert small["frames"] == 30 * 8 * 50 and small["pooled"] == pytest.approx(10 / 120, abs=1e-4)
    assert result["paper"]["B.A_full_data"] == {"episodes": 548_000, "pooled": pytest.approx(0.445, abs=1e-3)}
    image = cv2.imread(str(tmp_path / "scaling.png"))
    assert image is not None and image.shape[2] == 3 and (image < 250).any()


def test_a_point_without_probes_is_left_out(tmp_path):
    tool = _tool()
    _point(tmp_path, 25, {})
    assert tool.summary(tmp_path)["points"] == []


def test_demonstration_counts_are_whole_sessions(tmp_path):
    tool = _tool()
    with pytest.raises(SystemExit, match="multiple of 25"):
        tool.main(["run", "--demos", "30", "--steps", "1", "--out", str(tmp_path)])


def test_earlier_checkpoints_of_a_point_make_the_frames_curve_and_stay_out_of_its_point(tmp_path):
    tool = _tool()
    _point(tmp_path, 100, {1: [0, 4, 2, 10, 0, 0], 2: [2, 8, 2, 12, 2, 0]})
    point = tmp_path / "n000100"
    _probes(point / "probes_at00000010_s1.json", [0, 2, 0, 4, 0, 0])
    _probes(point / "probes_at00000010_s2.json", [0, 0, 2, 2, 0, 0])
    _probes(point / "probes_at00000020_s1.json", [0, 4, 0, 8, 0, 0])
    tool.plot(type("Args", (), {"out": str(tmp_path)}))
    result = json.loads((tmp_path / "scaling.json").read_text())
    (only,) = result["points"]
    assert only["pooled"] == pytest.approx(42 / 240, abs=1e-4) and only["probe_seeds"] == [1, 2]
    curve = result["frames_curve"]
    assert [(p["steps"], p["frames"], p["episodes"]) for p in curve] == [
        (10, 10 * 400, 240),
        (20, 20 * 400, 120),
        (40, 40 * 400, 240),
    ]
    assert curve[0]["pooled"] == pytest.approx(10 / 240, abs=1e-4) and curve[-1]["pooled"] == only["pooled"]
    assert cv2.imread(str(tmp_path / "scaling_frames.png")) is not None


def test_frame_steps_must_be_kept_checkpoints_of_the_largest_point(tmp_path, monkeypatch):
    tool = _tool()
    monkeypatch.setattr(tool, "_run", lambda *a, **k: None)  # no generating, no training
    for n in (25, 50):
        run = tmp_path / f"n{n:06d}" / "run"
        (run / "checkpoints" / "step_00000030").mkdir(parents=True)
        (run / "checkpoints" / "last").write_text("step_00000030")
        (run / "FINISHED").touch()
        for seed in (1, 2):
            _probes(run.parent / f"probes_s{seed}.json", [0] * 6)
    argv = ["run", "--demos", "50", "25", "--steps", "30", "--out", str(tmp_path), "--frame-steps", "10"]
    with pytest.raises(
        SystemExit, match=r"--frame-steps \[10\]: no such checkpoint of n000050 \(kept: \[30\]"
    ):
        tool.main(argv)
