"""The report's charts label every group distinctly: every prompt name in full, upright where many groups
leave too little room side by side."""

from __future__ import annotations

import cv2
import pytest

from sim.prompts import PROMPTS
from training.charts import HEIGHT, WIDTH, bar_chart, group_labels

NAMES = sorted(PROMPTS) + ["other"]


def _chart(tmp_path, groups: list[str], name: str):
    series = {"scripted": [(0.5, 0.3, 0.7)] * len(groups), "default": [(0.2, 0.1, 0.4)] * len(groups)}
    image = cv2.imread(bar_chart(tmp_path / f"{name}.png", "by prompt", groups, series))
    assert image is not None
    return image


def test_every_prompt_is_labelled_in_full():
    labels, upright = group_labels(NAMES, 650 / len(NAMES))
    assert labels == NAMES and upright  # 19 groups leave ~34 px each: too narrow side by side
    labels, upright = group_labels(["go", "lift", "count"], 200)
    assert labels == ["go", "lift", "count"] and not upright


def test_labels_cut_at_the_same_place_stay_distinct():
    long = ["put the " + "very " * 8 + "red duck", "put the " + "very " * 8 + "blue duck"]
    labels, _ = group_labels(long, 40)
    assert len(set(labels)) == 2 and all(len(label) <= 32 for label in labels)


@pytest.mark.parametrize("groups", [NAMES, ["go", "question about colour", "count"]], ids=["many", "few"])
def test_prompts_alike_in_their_first_words_draw_differently(tmp_path, groups):
    # The chart used to cut labels at 14 characters: both of these were "question about".
    other = ["question about shape" if g == "question about colour" else g for g in groups]
    colour, shape = _chart(tmp_path, groups, "colour"), _chart(tmp_path, other, "shape")
    assert colour.shape == shape.shape and (colour != shape).any()
    if groups is NAMES:  # upright labels: the canvas grows under the axis, the plot keeps its size
        assert colour.shape[0] > HEIGHT and colour.shape[1] == WIDTH
    else:
        assert colour.shape == (HEIGHT, WIDTH, 3)
