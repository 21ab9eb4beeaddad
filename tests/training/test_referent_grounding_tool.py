"""tools/referent_grounding.py: frames with the X in view beside other objects, the readout's pick, and its
scores."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tools_testlib import load_tool

from training.generate import GenerateConfig, generate

NAN = float("nan")


def test_the_pick_is_the_object_in_view_nearest_the_prediction():
    tool = load_tool("referent_grounding")
    candidates = np.array(
        [
            [[0.0, 0.0], [10.0, 0.0], [NAN, NAN]],
            [[0.0, 0.0], [10.0, 0.0], [-5.0, -5.0]],
            [[3.0, 3.0], [NAN, NAN], [NAN, NAN]],
        ],
        np.float32,
    )
    predicted = np.array([[8.0, 1.0], [-4.0, -3.0], [100.0, 100.0]], np.float32)
    # A missing object (NaN) is never picked, however near its row's zeros the prediction would be.
    assert tool.picks(predicted, candidates).tolist() == [1, 2, 0]


def test_scores_split_by_depth_and_by_whether_the_x_is_nearest_the_reticle():
    tool = load_tool("referent_grounding")
    data = {"which": np.array([0, 1, 1, 0]), "depth": np.array([1.0, 2.0, 4.0, 1.2], np.float32)}
    out = tool.scores(np.array([0, 1, 0, 1]), data, np.arange(4))
    assert out["frames"] == 4 and out["accuracy"] == 0.5
    assert out["near"] == {"frames": 2, "accuracy": 0.5}
    assert out["mid"] == {"frames": 1, "accuracy": 1.0} and out["far"] == {"frames": 1, "accuracy": 0.0}
    assert out["x_not_nearest_reticle"] == {"frames": 2, "accuracy": 0.5}
    # Always taking the object nearest the reticle (index 0: candidates are sorted by it) is right exactly
    # where the X is that object.
    base = tool.baselines({**data, "candidates": np.zeros((4, 3, 2), np.float32)}, np.arange(4))
    assert base["nearest_reticle"]["accuracy"] == 0.5 and base["chance"] == pytest.approx(1 / 3, abs=1e-3)
    assert base["nearest_reticle"]["x_not_nearest_reticle"]["accuracy"] == 0.0


def test_collect_keeps_frames_with_the_x_beside_another_object(tmp_path):
    tool = load_tool("referent_grounding")
    generate(GenerateConfig(out=str(tmp_path), episodes=3, seed=5, prompts=("lift",)), progress=False)
    data = tool.collect([tmp_path], episodes=3, stride=2)
    n = len(data["frames"])
    assert n > 0 and data["frames"].dtype == np.uint8 and data["frames"].shape[1:] == (72, 96, 3)
    assert data["words"].shape == (n, 16) and (data["words"][:, 0] != 0).all()  # the instruction's words
    present = ~np.isnan(data["candidates"][:, :, 0])
    assert (present.sum(axis=1) >= 2).all() and present[np.arange(n), data["which"]].all()
    half_x = math.degrees(math.atan(math.tan(math.radians(30)) * 96 / 72))
    assert (np.abs(data["candidates"][present][:, 0]) <= half_x + 1e-3).all()
    # Sorted nearest the reticle first.
    off = np.hypot(data["candidates"][:, :, 0], data["candidates"][:, :, 1])
    assert (np.nan_to_num(np.diff(off, axis=1), nan=0.0) >= -1e-4).all()
    assert (data["depth"] > 0).all() and set(data["owner"].tolist()) <= {0, 1, 2}
    with pytest.raises(SystemExit, match="no step"):
        tool.collect([tmp_path], episodes=0, stride=2)


def _coloured_patches(n: int, seed: int) -> dict[str, np.ndarray]:
    """Frames of two 16-pixel squares, one red and one blue, at random places, and the words "lift the red
    duck" or "lift the blue duck": the X is the square of the colour named."""
    from sim import language

    rng = np.random.default_rng(seed)
    frames = np.full((n, 72, 96, 3), 90, np.uint8)
    spots = np.full((n, 8, 2), np.nan, np.float32)
    words, which = [], []
    for i in range(n):
        cells = rng.choice(6 * 5, 2, replace=False)
        for k, cell in enumerate(cells):
            row, col = divmod(int(cell), 6)
            frames[i, row * 14 : row * 14 + 14, col * 16 : col * 16 + 16] = (
                (220, 30, 30) if k == 0 else (30, 30, 220)
            )
            spots[i, k] = ((col + 0.5) / 6 * 2 - 1, 1 - (row + 0.5) / 5 * 2)
        named = int(rng.integers(2))
        which.append(named)
        words.append(language.encode(f"lift the {('red', 'blue')[named]} duck", 16).astype(np.int64))
    return {
        "frames": frames,
        "words": np.stack(words),
        "candidates": spots * 30.0,
        "spots": spots,
        "which": np.asarray(which),
        "depth": np.full(n, 2.0, np.float32),
        "owner": np.arange(n),
    }


def test_the_scoring_readout_learns_which_object_the_words_name_and_the_deaf_arm_cannot():
    tool = load_tool("referent_grounding")
    data = _coloured_patches(200, seed=3)
    held = data["owner"] % 5 == 0
    heard = tool.run_arm("words", data, held, steps=80, seed=0, readout="score")
    deaf = tool.run_arm("no-words", data, held, steps=80, seed=0, readout="score")
    assert heard["frames"] == deaf["frames"] == 40 and heard["train_frames"] == 160
    assert heard["accuracy"] >= 0.9  # the colour named is in the features where each square lies
    assert deaf["accuracy"] <= 0.8  # without the words, which of two squares is a coin toss (0.8: p < 1e-3)
