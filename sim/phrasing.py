"""Words from `Instruction`s (`render`) and `Instruction`s from words (`parse`); answers both ways.

One template table serves both directions: `render` fills a template's slots with noun phrases, and `parse`
matches the same templates (plus a few parse-only ones) over `language.normalise(text)`, so typos are
corrected first and every rendered instruction parses back. Noun phrases follow a small grammar:

    NP   := ("something" | "anything") [colour] | [det] adj* noun [negation] [anchor]
    adj  := colour | "non" colour | shape or size word (ignored)
    anchor := ["that"|"which" ["is"|"are"]] (on | in | under | near ...) NP

When a text parses several ways, the reading whose first noun phrase is longest wins ("put the duck on the
bed on the table": the duck on the bed goes on the table). `render` therefore writes anchors of a second noun
phrase as relative clauses ("...on the table that is near the door") so that they cannot be read as the top
relation. Catalogue names and their synonyms live in `sim.lexicon`.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import replace
from functools import cache

import numpy as np

from sim import language
from sim.catalogue import CONTAINERS
from sim.instructions import Instruction, Ref
from sim.lexicon import (
    COLOUR_WORDS,
    DETERMINERS,
    GENERIC_NOUNS,
    IGNORED_ADJECTIVES,
    NEGATIONS,
    NOUNS,
    NUMBER_WORDS,
    POSITION_PHRASES,
    RELATION_PHRASES,
    RELATION_PHRASES_PARSED,
    name_options,
    shape_words,
)

FORBIDDEN_BY_MODIFIER = {"not bed, door, or window": frozenset({"bed", "door", "window"})}
"""Words a modifier forbids the setter to use (paper, table "Modifiers used in language games")."""

# Templates per kind. {X} is the target, {Y} the reference, {L} the row members, {P} a position phrase.
# The first template of each kind is the probe task's own phrasing (paper, "Scripted Probe Tasks").
TEMPLATES: dict[str, tuple[str, ...]] = {
    "go": (
        "go near {X}",
        "go to {X}",
        "walk to {X}",
        "walk over to {X}",
        "move to {X}",
        "go over to {X}",
        "run to {X}",
        "go towards {X}",
        "find {X} and go to it",
    ),
    "lift": (
        "lift {X}",
        "pick up {X}",
        "pick {X} up",
        "lift up {X}",
        "grab {X} and lift it",
        "raise {X}",
        "hold {X} up in the air",
    ),
    "position": (
        "put {X} near {Y}",
        "place {X} near {Y}",
        "move {X} near {Y}",
        "put {X} next to {Y}",
        "position {X} near {Y}",
        "take {X} to {Y}",
        "put {X} close to {Y}",
        "place {X} beside {Y}",
    ),
    "put_on": (
        "put {X} on {Y}",
        "put {X} on top of {Y}",
        "place {X} on {Y}",
        "place {X} onto {Y}",
        "put {X} onto {Y}",
        "set {X} on top of {Y}",
        "move {X} onto {Y}",
        "put {X} in {Y}",
        "put {X} inside {Y}",
    ),
    "put_under": (
        "put {X} under {Y}",
        "put {X} underneath {Y}",
        "place {X} beneath {Y}",
        "put {X} below {Y}",
        "hide {X} under {Y}",
        "move {X} underneath {Y}",
    ),
    "touch": (
        "touch {Y} with {X}",
        "touch {Y} using {X}",
        "use {X} to touch {Y}",
        "take {X} and touch {Y} with it",
        "pick up {X} and touch {Y} with it",
        "hit {Y} with {X}",
    ),
    "bring": (
        "bring me {X}",
        "bring {X} to me",
        "get me {X}",
        "give me {X}",
        "bring {X} here",
        "bring {X} over to me",
        "come here with {X}",
    ),
    "row": (
        "put {L} in a row",
        "make a row with {L}",
        "line up {L}",
        "place {L} in a line",
        "arrange {L} in a row",
        "put {L} in a straight line",
        "make a line with {L}",
    ),
    "position_yourself": (
        "stand {P}",
        "go stand {P}",
        "position yourself {P}",
        "come and stand {P}",
        "go {P}",
    ),
    "colour": (
        "what colour is {X}",
        "what is the colour of {X}",
        "tell me the colour of {X}",
        "which colour is {X}",
        "what colour does {X} have",
        "can you tell me what colour {X} is",
    ),
    "existence": (
        "is there {X} in the room",
        "is there {X} anywhere",
        "is there {X} here",
        "does the room have {X}",
        "are there any {X} in the room",
        "is there {X} somewhere in the room",
    ),
    "count": (
        "how many {X} are there in the room",
        "how many {X} are there",
        "how many {X} are in the room",
        "count the {X}",
        "tell me how many {X} there are",
        "what is the number of {X} in the room",
        "count how many {X} are in the room",
    ),
}
PARSE_ONLY_TEMPLATES: dict[str, tuple[str, ...]] = {
    "go": ("go {X}", "walk {X}", "stand near {X}", "go close to {X}", "go next to {X}", "get close to {X}"),
    "lift": ("hold up {X}", "pick {X}", "grab {X}", "elevate {X}", "carry {X}"),
    "position": ("bring {X} near {Y}", "put {X} beside {Y}", "move {X} next to {Y}", "move {X} close to {Y}"),
    "put_on": (
        "put {X} in {Y}",
        "put {X} inside {Y}",
        "put {X} into {Y}",
        "place {X} in {Y}",
        "set {X} on {Y}",
    ),
    "touch": ("touch {Y} with {X}",),
    "bring": ("give {X} to me", "bring {X}"),
    "count": ("count {X}", "how many {X} can you count", "how many {X}"),
    "existence": ("is there {X}", "are there {X}", "do you see {X} in the room"),
    "colour": ("color of {X}", "what color {X}"),
}
MODIFIER_TEMPLATES: dict[tuple[str, str], tuple[str, ...]] = {
    ("go", "use proximity words"): ("go near {X}", "go close to {X}", "go next to {X}", "stand near {X}"),
    ("position", "use proximity words"): ("put {X} near {Y}", "put {X} next to {Y}", "put {X} close to {Y}"),
    ("put_on", "use vertical position words"): ("put {X} on top of {Y}", "set {X} on top of {Y}"),
    ("put_under", "use vertical position words"): ("put {X} underneath {Y}", "place {X} beneath {Y}"),
}
"""Templates a modifier prefers; kinds and modifiers not listed use `TEMPLATES`."""

_CONTAINER_TEMPLATES = ("put {X} in {Y}", "put {X} inside {Y}")
"""put_on templates that only fit a container (storage box, chest)."""
_FILLER_PREFIXES = (("please",), ("can", "you"), ("could", "you"), ("now",), ("i", "want", "you", "to"))
_FILLER_SUFFIXES = (("please",), ("now",), ("for", "me"))
_RENDER_TRIES = 12
PARSE_MAX_WORDS = 40
"""Texts longer than this many words are not instructions `parse` reads (it returns None)."""


# ---------------------------------------------------------------------------------------------- rendering


def render(instruction: Instruction, rng: np.random.Generator, modifier: str | None = None) -> str:
    """Returns the words a setter says for an instruction (at most 16 tokens where the refs allow)."""
    if not isinstance(instruction, Instruction):
        raise ValueError(f"instruction: {type(instruction).__name__}; expected an Instruction")
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: {type(rng).__name__}; expected a numpy.random.Generator")
    _check_slots(instruction)
    forbidden = FORBIDDEN_BY_MODIFIER.get(modifier or "", frozenset())
    best = None
    for _ in range(_RENDER_TRIES):
        text = _render_once(instruction, rng, modifier)
        words = language.normalise(text)
        if forbidden & set(words):
            continue
        if len(words) <= language.MAX_TOKENS:
            return text
        if best is None or len(words) < len(language.normalise(best)):
            best = text
    if best is None:
        raise ValueError(
            f"instruction: every phrasing names one of {sorted(forbidden)}, which modifier {modifier!r} forbids"
        )
    return best


def _check_slots(i: Instruction) -> None:
    needs_reference = i.kind in ("position", "put_on", "put_under", "touch")
    if i.kind == "row":
        if len(i.members) < 3:
            raise ValueError(f"Instruction.members: {len(i.members)} refs; a row needs 3 or more")
    elif i.kind == "position_yourself":
        if i.relation is None:
            raise ValueError("Instruction.relation: None; position_yourself needs one of RELATIONS")
    elif i.target is None:
        raise ValueError(f"Instruction.target: None; kind {i.kind!r} needs a target Ref")
    if needs_reference and i.reference is None:
        raise ValueError(f"Instruction.reference: None; kind {i.kind!r} needs a reference Ref")


def _choice(rng: np.random.Generator, options):
    return options[int(rng.integers(len(options)))]


def _render_once(i: Instruction, rng: np.random.Generator, modifier: str | None) -> str:
    templates = TEMPLATES[i.kind]
    if i.kind == "put_on" and i.reference is not None and i.reference.type not in CONTAINERS:
        templates = tuple(t for t in templates if t not in _CONTAINER_TEMPLATES)
    templates = MODIFIER_TEMPLATES.get((i.kind, modifier or ""), templates)
    template = _choice(rng, templates)
    plural = i.kind == "count" or "are there any" in template
    article = {"go": "the", "colour": "the", "touch": "the", "put_on": "the", "put_under": "the"}.get(i.kind)
    article = "a" if i.kind == "existence" else article
    slots = {}
    if i.target is not None and "{X}" in template:
        det = "" if template.startswith(("count the", "how many")) or plural else article
        slots["X"] = _render_ref(i.target, rng, modifier, det=det, plural=plural)
    if i.reference is not None and "{Y}" in template:
        slots["Y"] = _render_ref(i.reference, rng, modifier, det="the", relative=True)
    if "{L}" in template:
        parts = [_render_ref(m, rng, modifier, det="the", compact=True) for m in i.members]
        slots["L"] = ", ".join(parts[:-1]) + " and " + parts[-1]
    if "{P}" in template:
        slots["P"] = _choice(rng, POSITION_PHRASES[i.relation])
    text = template.format(**slots)
    if i.kind not in ("colour", "existence", "count") and rng.random() < 0.15:
        text = _choice(rng, ("please ", "can you ", "now ")) + text
    elif i.kind not in ("colour", "existence", "count") and rng.random() < 0.1:
        text = text + " please"
    text = re.sub(r"\s+", " ", text).strip()
    return text + ("?" if i.kind in ("colour", "existence", "count") else "")


def _render_ref(
    ref: Ref,
    rng: np.random.Generator,
    modifier: str | None,
    det: str | None = None,
    plural: bool = False,
    relative: bool = False,
    compact: bool = False,
) -> str:
    """Returns a noun phrase for a Ref; `relative` writes its anchor as a relative clause, `compact` keeps
    negation short ("the non red duck")."""
    if det is None:
        det = _choice(rng, ("the", "a"))
    adjectives = []
    if modifier == "use shape words" and ref.type is not None and shape_words(ref.type):
        adjectives.append(_choice(rng, shape_words(ref.type)))
    if ref.colour is not None:
        adjectives.append(ref.colour)
    if ref.type is None and ref.category == "object":
        if plural:
            noun = _choice(rng, ("objects", "things", "toys"))
        elif not adjectives and det != "the" and rng.random() < 0.5:
            det, noun = "", _choice(rng, ("something", "anything") if det == "any" else ("something",))
        else:
            noun = _choice(rng, ("object", "toy", "thing") if not adjectives else ("object", "toy", "one"))
    else:
        noun = _choice(rng, name_options(ref, plural=plural))
    words = [*adjectives, noun]
    if ref.not_colour is not None:
        be = "are" if plural else "is"
        negation = _choice(rng, (f"that {be} not {{c}}", f"which {be} not {{c}}", "non", "that isnt {c}"))
        if negation == "non" or compact or (plural and "isnt" in negation):
            words.insert(len(words) - 1, f"non {ref.not_colour}")
        else:
            words.append(negation.format(c=ref.not_colour))
    if det == "a" and words[0][0] in "aeiou":
        det = "an"
    phrase = " ".join([det, *words] if det else words)
    if ref.anchor is not None:
        relation = _choice(rng, RELATION_PHRASES[ref.anchor_relation])
        if modifier == "use vertical position words" and ref.anchor_relation in ("on", "under"):
            relation = _choice(rng, RELATION_PHRASES[ref.anchor_relation][-2:])
        if relative or ref.not_colour is not None or rng.random() < 0.3:
            relation = ("that are " if plural else _choice(rng, ("that is ", "which is "))) + relation
        phrase += f" {relation} " + _render_ref(ref.anchor, rng, modifier, det="the", relative=True)
    return phrase


# ----------------------------------------------------------------------------------------------- parsing


_RENDER_TEMPLATE_COUNT = sum(len(t) for t in TEMPLATES.values())


@cache
def _compiled() -> tuple[tuple[str, tuple[str, ...], str], ...]:
    """Returns every (kind, normalised template items), render templates first, in a fixed order."""
    out = []
    for table in (TEMPLATES, PARSE_ONLY_TEMPLATES):
        for kind, templates in table.items():
            for template in templates:
                items: list[str] = []
                for piece in re.split(r"(\{[XYLP]\})", template):
                    if re.fullmatch(r"\{[XYLP]\}", piece):
                        items.append(piece)
                    else:
                        items.extend(language.normalise(piece))
                out.append((kind, tuple(items), template))
    return tuple(out)


def parse(text: str) -> Instruction | None:
    """Returns the Instruction a text asks for, or None if no template reads it (never raises)."""
    found = _parse(text)
    return None if found is None else found[0]


def _parse(text: str) -> tuple[Instruction, str] | None:
    try:
        words = language.normalise(text, max_words=PARSE_MAX_WORDS + 1) if isinstance(text, str) else []
        if not words or len(words) > PARSE_MAX_WORDS:
            return None
        found = _parse_words(tuple(words), text)
        stripped = _strip_fillers(list(words))
        if found is None and stripped != words:
            found = _parse_words(tuple(stripped), text)
        return found
    except RecursionError:  # pragma: no cover - bounded by PARSE_MAX_WORDS and the anchor depth
        return None


def _strip_fillers(words: list[str]) -> list[str]:
    changed = True
    while changed and words:
        changed = False
        for filler in _FILLER_PREFIXES:
            if tuple(words[: len(filler)]) == filler and len(words) > len(filler):
                words, changed = words[len(filler) :], True
        for filler in _FILLER_SUFFIXES:
            if tuple(words[-len(filler) :]) == filler and len(words) > len(filler):
                words, changed = words[: -len(filler)], True
    return words


def _parse_words(words: tuple[str, ...], text: str) -> tuple[Instruction, str] | None:
    best = None  # ((-first slot length, template index), instruction, template)
    for index, (kind, items, template) in enumerate(_compiled()):
        for slots, first_len in _match(items, 0, words, 0, {}):
            instruction = _build(kind, slots, text)
            if instruction is not None:
                # Render templates before parse-only ones, then the longest first noun phrase.
                key = (index >= _RENDER_TEMPLATE_COUNT, -first_len, index)
                if best is None or key < best[0]:
                    best = (key, instruction, template)
    return None if best is None else best[1:]


def matched_template(text: str) -> str | None:
    """Returns the template `parse` reads a text with, or None."""
    found = _parse(text)
    return None if found is None else found[1]


def _match(items, k, words, i, slots, first_len=None):
    """Yields (slots, length of the first slot) for every way the template items cover words[i:]."""
    if k == len(items):
        if i == len(words):
            yield dict(slots), first_len or 0
        return
    item = items[k]
    if item in ("{X}", "{Y}"):
        for ref, j in _noun_phrases(words, i):
            slots[item] = ref
            yield from _match(items, k + 1, words, j, slots, first_len if first_len is not None else j - i)
        slots.pop(item, None)
    elif item == "{L}":
        for refs, j in _noun_phrase_lists(words, i):
            slots[item] = refs
            yield from _match(items, k + 1, words, j, slots, first_len if first_len is not None else j - i)
        slots.pop(item, None)
    elif item == "{P}":
        for relation, phrase in POSITION_PHRASE_WORDS:
            if words[i : i + len(phrase)] == phrase:
                slots[item] = relation
                yield from _match(items, k + 1, words, i + len(phrase), slots, first_len)
        slots.pop(item, None)
    elif i < len(words) and words[i] == item:
        yield from _match(items, k + 1, words, i + 1, slots, first_len)


def _build(kind: str, slots: dict, text: str) -> Instruction | None:
    target, reference = slots.get("{X}"), slots.get("{Y}")
    if kind in ("lift", "bring", "position", "put_on", "put_under", "touch", "row"):
        for ref in (target, *slots.get("{L}", ())):
            if ref is not None and ref.category != "object":
                return None  # only small objects move
    if kind == "row":
        return Instruction(kind, members=tuple(slots["{L}"]), text=text)
    if kind == "position_yourself":
        return Instruction(kind, relation=slots["{P}"], text=text)
    return Instruction(kind, target=target, reference=reference, text=text)


def _noun_phrase_lists(words, i):
    """Yields (refs, end) for "NP, NP and NP" lists of three or more noun phrases."""

    def rest(j, acc):
        for ref, k in _noun_phrases(words, j):
            if len(acc) >= 2 and k > 0:
                yield acc + [ref], k
            yield from rest(k, acc + [ref])
            if k < len(words) and words[k] == "and":
                for last, m in _noun_phrases(words, k + 1):
                    if len(acc) + 2 >= 3:
                        yield acc + [ref, last], m

    seen = set()
    for refs, end in rest(i, []):
        if len(refs) >= 3 and (tuple(refs), end) not in seen:
            seen.add((tuple(refs), end))
            yield refs, end


POSITION_PHRASE_WORDS: tuple[tuple[str, tuple[str, ...]], ...] = tuple(
    (relation, tuple(language.normalise(p)))
    for relation, phrases in POSITION_PHRASES.items()
    for p in phrases
)
_RELATION_WORDS = tuple(
    (relation, tuple(language.normalise(p)))
    for relation, phrases in RELATION_PHRASES_PARSED.items()
    for p in phrases
)
_NEGATION_WORDS = tuple(
    tuple(w for piece in n.split("{c}") for w in (*language.normalise(piece), "{c}"))[:-1] for n in NEGATIONS
)


def _noun_phrases(words: tuple[str, ...], i: int, depth: int = 0):
    """Yields (Ref, end) for every noun phrase starting at words[i]."""
    n = len(words)
    if i >= n or depth > 3:
        return
    if words[i] in ("something", "anything"):
        yield Ref("object"), i + 1
        if i + 1 < n and words[i + 1] in COLOUR_WORDS:
            yield Ref("object", colour=COLOUR_WORDS[words[i + 1]]), i + 2
        return
    j = i + 1 if words[i] in DETERMINERS else i
    colour = not_colour = None
    while j < n:
        w = words[j]
        if w in COLOUR_WORDS and colour is None:
            colour = COLOUR_WORDS[w]
        elif w == "non" and j + 1 < n and words[j + 1] in COLOUR_WORDS and not_colour is None:
            not_colour = COLOUR_WORDS[words[j + 1]]
            j += 1
        elif w not in IGNORED_ADJECTIVES:
            break
        j += 1
    heads = []
    for length in (3, 2, 1):
        head = words[j : j + length]
        if len(head) == length and head in NOUNS:
            heads.append((NOUNS[head], j + length))
    if j < n and words[j] in GENERIC_NOUNS:
        heads.append((("object", None), j + 1))
        if words[j] == "toy" and j + 1 < n:  # "the toy car"
            heads += [
                (NOUNS[words[j + 1 : j + 1 + k]], j + 1 + k)
                for k in (3, 2, 1)
                if words[j + 1 : j + 1 + k] in NOUNS
            ]
    for (category, type_), end in heads:
        base = Ref(category, type_, colour, not_colour)
        for ref, k in _negations(base, words, end):
            yield ref, k
            yield from _anchors(ref, words, k, depth)


def _negations(ref: Ref, words, i):
    yield ref, i
    if ref.not_colour is not None:
        return
    for pattern in _NEGATION_WORDS:
        end = i + len(pattern)
        if end > len(words):
            continue
        colour = None
        for p, w in zip(pattern, words[i:end], strict=True):
            if p == "{c}" and w in COLOUR_WORDS:
                colour = COLOUR_WORDS[w]
            elif p != w:
                break
        else:
            if colour is not None:
                yield replace(ref, not_colour=colour), end


def _anchors(ref: Ref, words, i, depth):
    starts = [i]
    if words[i : i + 1] in (("that",), ("which",)):
        starts = [i + 2] if words[i + 1 : i + 2] in (("is",), ("are",)) else []
    for start in starts:
        for relation, phrase in _RELATION_WORDS:
            if words[start : start + len(phrase)] == phrase:
                for anchor, end in _noun_phrases(words, start + len(phrase), depth + 1):
                    yield replace(ref, anchor_relation=relation, anchor=anchor), end


# ----------------------------------------------------------------------------------------------- answers

ANSWER_KINDS = ("colour", "existence", "count")
_YES = frozenset({"yes", "yeah", "yep", "yup", "yea", "sure", "correct"})
_NO = frozenset({"no", "nope", "nah", "not", "isnt", "arent", "none"})
_NONE = frozenset({"none", "no", "nothing", "nil"})
_ANSWER_WORDS = sorted(set(COLOUR_WORDS) | _YES | _NO | set(NUMBER_WORDS))
_NOT_TYPOS = frozenset({"for", "read", "thee", "tree", "there", "then", "the"})
ANSWER_TYPO_CUTOFF = 0.85
"""`difflib` ratio at which an unknown word counts as an answer word in `parse_answer`."""


def answer_text(kind: str, value, rng: np.random.Generator) -> str:
    """Returns a solver's answer in words: a colour name, "yes"/"no", or a number word (canonical form)."""
    if kind == "colour":
        if value not in COLOUR_WORDS.values():
            raise ValueError(f"value: {value!r}; a colour answer needs a catalogue colour")
        return _choice(rng, ("{}", "{}", "it is {}", "its {}")).format(value)
    if kind == "existence":
        if not isinstance(value, bool | np.bool_):
            raise ValueError(f"value: {value!r}; an existence answer needs a bool")
        return _choice(rng, ("yes", "yes", "yes there is") if value else ("no", "no", "no there isnt"))
    if kind == "count":
        if (
            isinstance(value, bool)
            or not isinstance(value, int | np.integer)
            or not 0 <= value < len(NUMBER_WORDS)
        ):
            raise ValueError(f"value: {value!r}; a count answer needs an int in 0..{len(NUMBER_WORDS) - 1}")
        word = NUMBER_WORDS[int(value)]
        return _choice(rng, ("{}", "{}", "there are {}" if value != 1 else "there is {}")).format(word)
    raise ValueError(f"kind: {kind!r}; allowed: {ANSWER_KINDS}")


def parse_answer(kind: str, text: str) -> str | bool | int | None:
    """Returns the colour, bool or int a text answers (the first answer word wins), or None (never raises
    on any text; a bad kind is a ValueError). Digits count as numbers ("3" = "three")."""
    if kind not in ANSWER_KINDS:
        raise ValueError(f"kind: {kind!r}; allowed: {ANSWER_KINDS}")
    if not isinstance(text, str):
        return None
    saw_none = False
    for raw in text.lower().split()[: language.MAX_TOKENS]:
        word = language.strip_punctuation(raw)
        if not word:
            continue
        # Known answer words first, then the paper's corrections without difflib (which reads "read" as red).
        candidates = (word,) if word in _YES | _NO | _NONE or word.isdigit() else _corrected(word)
        for w in candidates:
            if kind == "colour" and w in COLOUR_WORDS:
                return COLOUR_WORDS[w]
            if kind == "existence" and w in _YES | _NO:
                return w in _YES
            if kind == "count":
                if w.isascii() and w.isdigit() and len(w) <= 3:
                    return int(w)
                if w in NUMBER_WORDS:
                    return NUMBER_WORDS.index(w)
                saw_none = saw_none or w in _NONE
    return 0 if saw_none else None


def _corrected(word: str) -> tuple[str, ...]:
    corrected = language.correct_word(word, fuzzy=False)
    if corrected != (language.UNK,) or len(word) < 3 or word in _NOT_TYPOS:
        return corrected
    # A small typo of an answer word ("thre", "yelow") counts; a loose match ("read" -> red) does not.
    return tuple(difflib.get_close_matches(word, _ANSWER_WORDS, n=1, cutoff=ANSWER_TYPO_CUTOFF))
