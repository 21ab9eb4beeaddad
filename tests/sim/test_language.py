"""Tests for the paper's text preprocessing (`sim.language`)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim import language
from sim.catalogue import FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS


def test_vocabulary_layout_is_stable():
    assert language.VOCAB[:2] == ("<pad>", "<unk>")
    assert (language.PAD_ID, language.UNK_ID) == (0, 1)
    assert len(language.PAPER_VOCAB) == 551
    assert language.VOCAB[2:553] == language.PAPER_VOCAB
    assert language.VOCAB[553:] == language.APPENDED_WORDS
    assert len(set(language.VOCAB)) == len(language.VOCAB)


def test_catalogue_words_and_answers_are_in_the_vocabulary():
    words = {w for name in SMALL_OBJECTS + FURNITURE for w in name.split()}
    words |= set(OBJECT_COLOURS) | {"zero", "one", "two", "three", "four", "five", "yes", "no"}
    missing = sorted(w for w in words if language.word_id(w) == language.UNK_ID)
    assert not missing


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("What colour is the Rubber Duck?", ["what", "color", "is", "the", "rubber", "duck"]),
        ("theduck", ["the", "duck"]),  # step 2: two vocabulary words run together
        ("how many chairs", ["how", "many", "chair"]),  # step 3: typo table
        ("-yesno", ["yes", "no"]),  # punctuation stripped first, then split
        ("whats", ["what", "is"]),  # a correction of several words
        ("pick up teh duk", ["pick", "up", "the", "duck"]),  # step 4: difflib
        ("isn't", ["isnt"]),
        ("3", ["three"]),
        ("qqqqqqqq", ["<unk>"]),
        ("", []),
        ("!!! ...", []),
    ],
)
def test_normalise_follows_the_four_steps(text, words):
    assert language.normalise(text) == words


def test_encode_pads_and_truncates_to_16():
    ids = language.encode("lift the red duck")
    assert ids.dtype == np.int32 and ids.shape == (16,)
    assert language.decode(ids) == "lift the red duck"
    assert (ids[4:] == language.PAD_ID).all()
    long = language.encode(" ".join(["duck"] * 40))
    assert long.shape == (16,) and (long == language.word_id("duck")).all()
    assert language.encode("duck", length=4).shape == (4,)


def test_bad_arguments_name_the_field():
    with pytest.raises(ValueError, match="length"):
        language.encode("duck", length=0)
    with pytest.raises(ValueError, match="ids"):
        language.decode([0, 9999])


def test_long_garbage_is_cheap_and_bounded():
    words = language.normalise(" ".join(f"zq{i}x" for i in range(5000)))
    assert len(words) == language.MAX_WORDS
    assert language.normalise("x" * 10_000) == ["<unk>"]


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=200))
def test_encode_never_raises_and_is_idempotent(text):
    ids = language.encode(text)
    assert ids.shape == (16,) and ids.dtype == np.int32
    assert ((ids >= 0) & (ids < len(language.VOCAB))).all()
    assert (language.encode(language.decode(ids)) == ids).all()


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.sampled_from(["duck", "😀", "\x00", "\u200b", "ßß", "red,blue", "  ", "İ", "<unk>"]), max_size=60
    )
)
def test_odd_characters_never_raise(pieces):
    text = " ".join(pieces)
    assert len(language.normalise(text)) <= language.MAX_WORDS
    assert (language.encode(language.decode(language.encode(text))) == language.encode(text)).all()


def test_huge_inputs_never_raise():
    for text in ("a" * 10_000, "😀" * 10_000, "\x00\x01\x02" * 3000, ". " * 5000):
        assert language.encode(text).shape == (16,)


def test_heard_as_marks_the_words_a_policy_does_not_know():
    assert language.heard_as("Lift the red duck!") == "lift the red duck"
    assert language.heard_as("lift the " + "q" * 60) == "lift the <unk:" + "q" * 60 + ">"
    assert language.heard_as(" ".join(["duck"] * 40)).split() == ["duck"] * language.MAX_TOKENS
