"""`tools/scaling_curve.py`: a point's pooled probe success over its probe seeds, its frames, the chart,
and the demonstration counts it accepts."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import cv2
import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "scaling_curve.py"


def _tool():
    spec = importlib.util.spec_from_file_location("scaling_curve", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _point(out: Path, demos: int, wins: dict[int, list[int]], step: int = 40) -> None:
    """A point's directory as `run` leaves it: its run's config and last checkpoint, and probe files
    whose task k has wins[seed][k] of 20."""
    run = out / f"n{demos:06d}" / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "checkpoints" / "last").write_text(f"step_{step:08d}")
    (run / "train_config.json").write_text(
        json.dumps({"agent": {}, "train": {"batch_size": 8, "unroll": 50}})
    )
    tool = _tool()
    for seed, counts in wins.items():
        probes = {k: {"success": w / 20, "episodes": 20} for k, w in zip(tool.KINDS, counts, strict=True)}
        (run.parent / f"probes_s{seed}.json").write_text(json.dumps({**probes, "outcomes": {}}))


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
