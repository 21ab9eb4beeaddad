"""Setter metrics: object mentions judged against the room, word counts, utterances, 1-gram entropy."""

from __future__ import annotations

import math

import pytest

from training.setter_metrics import SetterEpisode, mention_correct, mentions, setter_metrics

ROOM = frozenset({("red", "rubber duck"), ("blue", "dining table"), ("green", "robot")})


def test_mentions_find_names_with_their_colours():
    assert mentions("Lift the red duck") == [("red", "rubber duck")]
    assert mentions("put the green robot on the table") == [("green", "robot"), (None, "dining table")]
    assert mentions("turquoise teddy bear please") == [("aquamarine", "teddy")]  # canonical colour
    assert mentions("what colour is the sky") == []


def test_a_mention_is_correct_only_if_the_room_has_it_in_that_colour():
    assert mention_correct("lift the red duck", ROOM) is True
    assert mention_correct("lift the duck", ROOM) is True
    assert mention_correct("lift the blue duck", ROOM) is False  # a duck, but not a blue one
    assert mention_correct("lift the red duck and the helicopter", ROOM) is False
    assert mention_correct("go to the door", ROOM) is None  # names no object or furniture


def test_setter_metrics_over_episodes():
    episodes = [
        SetterEpisode(("lift the red duck",), ROOM),
        SetterEpisode(("lift the blue duck", "hello"), ROOM),
        SetterEpisode((), ROOM),
    ]
    m = setter_metrics(episodes)
    assert m["object_mention_accuracy"] == pytest.approx(0.5)
    assert m["mean_utterances_per_episode"] == pytest.approx(1.0)
    assert m["mean_utterance_words"] == pytest.approx((4 + 4 + 1) / 3)
    # words: lift x2, the x2, red, duck x2, blue, hello -> 9 words
    p = [2 / 9, 2 / 9, 1 / 9, 2 / 9, 1 / 9, 1 / 9]
    assert m["unigram_entropy_bits"] == pytest.approx(-sum(q * math.log2(q) for q in p))
    assert m["episodes"] == 3 and m["utterances_with_mentions"] == 2


def test_nothing_said_gives_nan_not_zero():
    m = setter_metrics([SetterEpisode((), ROOM)])
    assert m["mean_utterances_per_episode"] == 0.0
    assert math.isnan(m["object_mention_accuracy"]) and math.isnan(m["unigram_entropy_bits"])
