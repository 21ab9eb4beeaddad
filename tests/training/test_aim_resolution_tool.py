"""tools/aim_resolution.py: frames with the X alone in view, labelled with its direction, and the error
buckets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tools_testlib import load_tool

from training.generate import GenerateConfig, generate


def test_errors_are_bucketed_by_the_xs_offset_from_the_reticle():
    tool = load_tool("aim_resolution")
    truth = np.array([[1.0, 1.0], [5.0, 0.0], [0.0, -8.0], [30.0, 0.0]], np.float32)  # 1.4, 5, 8, 30 degrees
    error = np.array([[0.5, 0.0], [3.0, 0.0], [0.0, 1.0], [0.0, 10.0]], np.float32)
    out = tool.buckets(error, truth)
    assert out["centred"] == {
        "frames": 1, "median_abs_yaw_deg": 0.5, "median_abs_pitch_deg": 0.0, "within_cone": 1.0
    }  # fmt: skip
    assert out["off"]["frames"] == 2 and out["off"]["within_cone"] == 0.5
    assert out["far"]["frames"] == 1 and out["far"]["median_abs_pitch_deg"] == 10.0
    # Predicting "at the reticle" is never within the cone off it.
    assert tool.buckets(-truth, truth)["off"]["within_cone"] == 0.0
    assert tool.buckets(error[:0], truth[:0])["centred"] == {"frames": 0}


def test_collect_labels_the_x_alone_in_view(tmp_path):
    tool = load_tool("aim_resolution")
    generate(GenerateConfig(out=str(tmp_path), episodes=2, seed=5, prompts=("lift",)), progress=False)
    frames, angles, owners = tool.collect([tmp_path], episodes=2, stride=2)
    assert frames.dtype == np.uint8 and frames.shape[1:] == (72, 96, 3)
    assert len(frames) == len(angles) == len(owners) > 0
    half_x = math.degrees(math.atan(math.tan(math.radians(30)) * 96 / 72))  # the frame's half-angles
    assert (np.abs(angles[:, 0]) <= half_x + 1e-3).all() and (np.abs(angles[:, 1]) <= 30 + 1e-3).all()
    assert set(owners.tolist()) <= {0, 1}
    with pytest.raises(SystemExit, match="no step"):
        tool.collect([tmp_path], episodes=0, stride=2)
