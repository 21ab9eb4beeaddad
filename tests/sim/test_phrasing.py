"""Tests for rendering and parsing instructions and answers (`sim.phrasing`, `sim.lexicon`)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim import language, lexicon, phrasing
from sim.catalogue import FURNITURE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.instructions import (
    ANCHOR_RELATIONS,
    ARRANGEMENT_MEMBERS,
    ARRANGEMENTS,
    INSTRUCTION_KINDS,
    RELATIONS,
    STEP_KINDS,
    Instruction,
    Ref,
)
from sim.prompts import MODIFIERS

MOVABLE_KINDS = (
    "lift",
    "position",
    "put_on",
    "put_under",
    "touch",
    "bring",
    "push",
    "describe_location",
    "freestyle",
)


def _ref(rng: np.random.Generator, category: str | None = None, depth: int = 0) -> Ref:
    category = category or str(rng.choice(["object", "object", "furniture", "landmark"]))
    if category == "landmark":
        return Ref("landmark", str(rng.choice(lexicon.LANDMARK_KINDS)))
    types = SMALL_OBJECTS if category == "object" else FURNITURE
    type_ = None if category == "object" and rng.random() < 0.1 else str(rng.choice(types))
    colour = str(rng.choice(OBJECT_COLOURS)) if rng.random() < 0.4 or type_ is None else None
    not_colour = str(rng.choice(OBJECT_COLOURS)) if colour is None and rng.random() < 0.2 else None
    ref = Ref(category, type_, colour, not_colour)
    if depth == 0 and rng.random() < 0.25:
        relation = str(rng.choice(ANCHOR_RELATIONS))
        anchor = _ref(
            rng, "landmark" if relation == "near" and rng.random() < 0.3 else "furniture", depth + 1
        )
        ref = Ref(category, type_, colour, not_colour, relation, anchor)
    return ref


def random_instruction(rng: np.random.Generator, kind: str) -> Instruction:
    """Returns a random well-formed instruction of a kind."""
    if kind == "row":
        return Instruction(
            kind, members=tuple(_ref(rng, "object", 1) for _ in range(int(rng.integers(3, 5))))
        )
    if kind == "position_yourself":
        return Instruction(kind, relation=str(rng.choice(RELATIONS)))
    if kind == "arrange":
        shape = str(rng.choice(ARRANGEMENTS))
        lo, hi = ARRANGEMENT_MEMBERS[shape]
        members = tuple(_ref(rng, "object", 1) for _ in range(int(rng.integers(lo, hi + 1))))
        return Instruction(kind, members=members, arrangement=shape)
    if kind == "say_what_you_see":
        return Instruction(kind)
    if kind == "two_in_a_row":
        first, second = (str(k) for k in rng.choice(STEP_KINDS, size=2, replace=False))
        return Instruction(kind, steps=(random_instruction(rng, first), random_instruction(rng, second)))
    if kind == "push":
        target = _ref(rng, "object", 1)
        return Instruction(
            kind, target=target, reference=_ref(rng, "object", 1) if rng.random() < 0.5 else None
        )
    target = _ref(rng, "object" if kind in MOVABLE_KINDS or rng.random() < 0.5 else None)
    if kind in ("position", "put_on", "put_under", "touch"):
        category = "object" if kind == "touch" else str(rng.choice(["object", "furniture"]))
        return Instruction(kind, target=target, reference=_ref(rng, category))
    if kind == "count" and target.category == "landmark":
        target = _ref(rng, "furniture")
    return Instruction(kind, target=target)


def same(a: Instruction | None, b: Instruction) -> bool:
    """Returns whether a parse means the same as an instruction (text aside)."""
    return (
        a is not None
        and (a.kind, a.target, a.reference, a.relation, a.members, a.arrangement)
        == (b.kind, b.target, b.reference, b.relation, b.members, b.arrangement)
        and len(a.steps) == len(b.steps)
        and all(same(x, y) for x, y in zip(a.steps, b.steps, strict=True))
    )


@pytest.mark.parametrize("kind", INSTRUCTION_KINDS)
def test_parse_inverts_render(kind):
    rng = np.random.default_rng(INSTRUCTION_KINDS.index(kind))
    for n in range(150):
        instruction = random_instruction(rng, kind)
        modifier = None if n % 3 else str(rng.choice(list(MODIFIERS)))
        if modifier == "not bed, door, or window":
            modifier = None
        text = phrasing.render(instruction, rng, modifier)
        assert same(phrasing.parse(text), instruction), (text, instruction, phrasing.parse(text))


def test_every_template_renders_and_parses():
    rng = np.random.default_rng(7)
    for kind, templates in phrasing.TEMPLATES.items():
        seen = set()
        for _ in range(400):
            instruction = random_instruction(rng, kind)
            text = phrasing.render(instruction, rng)
            assert same(phrasing.parse(text), instruction), text
            seen.add(phrasing.matched_template(text))
        assert set(templates) <= seen, (kind, set(templates) - seen)


def _plurals() -> set[str]:
    return {p for t in (lexicon.OBJECT_NAMES, lexicon.FURNITURE_NAMES) for v in t.values() for _, p in v}


def test_plurals_normalise_to_their_singular():
    for table in (lexicon.OBJECT_NAMES, lexicon.FURNITURE_NAMES, lexicon.LANDMARK_NAMES):
        for type_, names in table.items():
            for singular, plural in names:
                key = tuple(language.normalise(plural))
                assert lexicon.NOUNS[key][1] == type_, (plural, key)
                assert lexicon.NOUNS[tuple(language.normalise(singular))][1] == type_


def test_rendered_words_are_vocabulary_words():
    rng = np.random.default_rng(3)
    plural_words = {w for p in _plurals() for w in p.split()}
    for n in range(600):
        kind = INSTRUCTION_KINDS[n % len(INSTRUCTION_KINDS)]
        text = phrasing.render(random_instruction(rng, kind), rng, None)
        for raw in text.lower().split():
            word = language.strip_punctuation(raw)
            known = word in language.VOCAB or word in plural_words
            known = known or all(w in language.VOCAB for w in language.TYPOS.get(word, ("<unk>",)))
            assert known, (word, text)
        assert language.UNK not in language.normalise(text)


def test_simple_instructions_fit_in_16_tokens():
    rng = np.random.default_rng(4)
    for kind in INSTRUCTION_KINDS:
        for _ in range(50):
            i = random_instruction(rng, kind)
            parts = i.steps or (i,)
            refs = [r for p in parts for r in (p.target, p.reference, *p.members)]
            if any(r is not None and r.anchor is not None for r in refs):
                continue  # anchors of anchors can run past 16 tokens; render then picks its shortest phrasing
            if len(i.members) > 3 or kind == "two_in_a_row":
                continue  # two instructions can run past 16 tokens; render then picks its shortest phrasing
            text = phrasing.render(i, rng)
            assert len(language.normalise(text)) <= 16, text


@pytest.mark.parametrize(
    ("text", "kind", "type_"),
    [
        ("Pick up teh red duk pls", "lift", "rubber duck"),
        ("lift the teddy bear", "lift", "teddy"),
        ("go to the armchair", "go", "arm chair"),
        ("go near the arm chair", "go", "arm chair"),
        ("go to the bookcase", "go", "book case"),
        ("walk to the book case", "go", "book case"),
        ("go near the table", "go", "dining table"),
        ("go near the box", "go", "storage box"),
        ("what colour is the picture?", "colour", "picture frame"),
        ("what color is the plant", "colour", "potted plant"),
        ("lift the lamp", "lift", "table lamp"),
        ("pick up the headphones", "lift", "headphones"),
        ("pick up the soccer ball", "lift", "football"),
        ("lift the airplane", "lift", "plane"),
        ("how many teddys are there", "count", "teddy"),
        ("go to the wall shelf", "go", "shelf"),
        ("go to the window", "go", "window"),
    ],
)
def test_synonyms_and_typos(text, kind, type_):
    parsed = phrasing.parse(text)
    assert parsed is not None and parsed.kind == kind and parsed.target.type == type_


def test_shelf_is_furniture_unless_on_the_wall():
    assert phrasing.parse("go to the shelf").target.category == "furniture"
    assert phrasing.parse("go to the wall shelf").target.category == "landmark"


def test_garbage_parses_to_none():
    for text in ("", "   ", "😀" * 50, "x" * 10_000, "duck " * 2000, "\x00\x01", "what", "lift", "lift the"):
        assert phrasing.parse(text) is None


@settings(max_examples=100, deadline=None)
@given(st.text(max_size=120))
def test_parse_never_raises(text):
    result = phrasing.parse(text)
    assert result is None or isinstance(result, Instruction)


def test_forbidden_words_modifier():
    rng = np.random.default_rng(0)
    modifier = "not bed, door, or window"
    ok = Instruction("go", target=Ref("furniture", "chair"))
    assert "bed" not in phrasing.render(ok, rng, modifier)
    with pytest.raises(ValueError, match="forbids"):
        phrasing.render(Instruction("go", target=Ref("landmark", "door")), rng, modifier)


def test_render_is_deterministic_and_validates():
    i = Instruction("put_on", target=Ref("object", "car", "red"), reference=Ref("furniture", "bed"))
    texts = [phrasing.render(i, np.random.default_rng(5)) for _ in range(2)]
    assert texts[0] == texts[1]
    with pytest.raises(ValueError, match="reference"):
        phrasing.render(Instruction("put_on", target=Ref("object", "car")), np.random.default_rng(0))
    with pytest.raises(ValueError, match="members"):
        phrasing.render(Instruction("row", members=(Ref("object", "car"),)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="rng"):
        phrasing.render(i, 3)


def test_answers_round_trip():
    rng = np.random.default_rng(0)
    for colour in OBJECT_COLOURS:
        assert phrasing.parse_answer("colour", phrasing.answer_text("colour", colour, rng)) == colour
    for value in (True, False):
        for _ in range(5):
            assert phrasing.parse_answer("existence", phrasing.answer_text("existence", value, rng)) is value
    for value in range(6):
        for _ in range(5):
            assert phrasing.parse_answer("count", phrasing.answer_text("count", value, rng)) == value


@pytest.mark.parametrize(
    ("kind", "text", "value"),
    [
        ("count", "3", 3),
        ("count", "There are 2.", 2),
        ("count", "zero", 0),
        ("count", "there are none", 0),
        ("count", "fourr", 4),
        ("colour", "yelow", "yellow"),
        ("colour", "It's yellow!", "yellow"),
        ("colour", "aqua", "aquamarine"),
        ("colour", "yellow, not red", "yellow"),
        ("colour", "i read it", None),
        ("existence", "Yeah", True),
        ("existence", "nope", False),
        ("existence", "", None),
        ("count", "😀" * 10_000, None),
    ],
)
def test_parse_answer(kind, text, value):
    assert phrasing.parse_answer(kind, text) == value


def test_answer_arguments_are_checked():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="kind"):
        phrasing.parse_answer("size", "big")
    with pytest.raises(ValueError, match="value"):
        phrasing.answer_text("count", 11, rng)
    with pytest.raises(ValueError, match="value"):
        phrasing.answer_text("colour", "beige", rng)
