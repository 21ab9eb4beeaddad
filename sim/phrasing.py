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
relation. Catalogue names and their synonyms live in `sim.lexicon`, the templates in `sim.templates`.
"""

from __future__ import annotations

__all__ = [
    "ANSWER_KINDS",
    "PROBE_ARTICLES",
    "TEMPLATES",
    "answer_text",
    "fixed_wording",
    "matched_template",
    "parse",
    "parse_answer",
    "render",
]

import re
from dataclasses import replace
from functools import cache

import numpy as np

from sim import language
from sim.answer_words import ANSWER_KINDS, answer_text, parse_answer
from sim.catalogue import CONTAINERS
from sim.instructions import ARRANGEMENT_MEMBERS, Instruction, Ref
from sim.lexicon import (
    COLOUR_WORDS,
    DETERMINERS,
    GENERIC_NOUNS,
    IGNORED_ADJECTIVES,
    NEGATIONS,
    NOUNS,
    POSITION_PHRASES,
    RELATION_PHRASES,
    RELATION_PHRASES_PARSED,
    name_options,
    shape_words,
)
from sim.templates import (
    ARRANGEMENT_PHRASES,
    MODIFIER_TEMPLATES,
    PAIR_CONNECTORS,
    PARSE_ONLY_TEMPLATES,
    TEMPLATES,
)

FORBIDDEN_BY_MODIFIER = {"not bed, door, or window": frozenset({"bed", "door", "window"})}
"""Words a modifier forbids the setter to use (paper, table "Modifiers used in language games")."""

_CONTAINER_TEMPLATES = ("put {X} in {Y}", "put {X} inside {Y}")
"""put_on templates that only fit a container (storage box, chest)."""
_FILLER_PREFIXES = (("please",), ("can", "you"), ("could", "you"), ("now",), ("i", "want", "you", "to"))
_FILLER_SUFFIXES = (("please",), ("now",), ("for", "me"))
_RENDER_TRIES = 12
PARSE_MAX_WORDS = 40
"""Texts longer than this many words are not instructions `parse` reads (it returns None)."""
_WORDED_QUESTIONS = ("colour", "existence", "count")
"""The question kinds whose rendering predates the other games (their draws are kept as they were)."""
_SPOKEN_KINDS = ("say_what_you_see", "describe_location")
_NO_TARGET_KINDS = ("row", "arrange", "position_yourself", "say_what_you_see", "two_in_a_row")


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
    elif i.kind == "arrange":
        if i.arrangement not in ARRANGEMENT_MEMBERS:
            raise ValueError(
                f"Instruction.arrangement: {i.arrangement!r}; allowed: {tuple(ARRANGEMENT_MEMBERS)}"
            )
        lo, hi = ARRANGEMENT_MEMBERS[i.arrangement]
        if not lo <= len(i.members) <= hi:
            raise ValueError(
                f"Instruction.members: {len(i.members)} refs; a {i.arrangement} takes {lo} to {hi}"
            )
    elif i.kind == "position_yourself":
        if i.relation is None:
            raise ValueError("Instruction.relation: None; position_yourself needs one of RELATIONS")
    elif i.kind == "two_in_a_row":
        for step in i.steps:
            _check_slots(step)
    elif i.target is None and i.kind not in _NO_TARGET_KINDS:
        raise ValueError(f"Instruction.target: None; kind {i.kind!r} needs a target Ref")
    if needs_reference and i.reference is None:
        raise ValueError(f"Instruction.reference: None; kind {i.kind!r} needs a reference Ref")


def _choice(rng: np.random.Generator, options):
    return options[int(rng.integers(len(options)))]


def _render_once(i: Instruction, rng: np.random.Generator, modifier: str | None, fillers: bool = True) -> str:
    if i.kind == "two_in_a_row":
        before, between = _choice(rng, PAIR_CONNECTORS)
        first, second = (_render_once(step, rng, modifier, fillers=False).rstrip("?") for step in i.steps)
        return before + first + between + second
    templates = TEMPLATES[i.kind]
    if i.kind == "put_on" and i.reference is not None and i.reference.type not in CONTAINERS:
        templates = tuple(t for t in templates if t not in _CONTAINER_TEMPLATES)
    if i.kind == "push":  # name the other object only when the instruction does
        templates = tuple(t for t in templates if ("{Y}" in t) == (i.reference is not None))
    templates = MODIFIER_TEMPLATES.get((i.kind, modifier or ""), templates)
    template = _choice(rng, templates)
    plural = i.kind == "count" or "are there any" in template
    article = {"go": "the", "colour": "the", "touch": "the", "put_on": "the", "put_under": "the"}.get(i.kind)
    article = "the" if i.kind in ("push", "describe_location") else article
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
    if "{A}" in template:
        slots["A"] = _choice(rng, ARRANGEMENT_PHRASES[i.arrangement])
    text = template.format(**slots)
    if i.kind in _SPOKEN_KINDS:  # questions too: no fillers; a question mark where the words ask one
        text = re.sub(r"\s+", " ", text).strip()
        return text + ("?" if text.startswith(("what", "where", "can")) else "")
    talk = i.kind not in _WORDED_QUESTIONS and fillers and not template.startswith("can you")
    if talk and rng.random() < 0.15:
        text = _choice(rng, ("please ", "can you ", "now ")) + text
    elif talk and rng.random() < 0.1:
        text = text + " please"
    text = re.sub(r"\s+", " ", text).strip()
    return text + ("?" if i.kind in _WORDED_QUESTIONS else "")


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


PROBE_ARTICLES: dict[str, tuple[str, str]] = {
    "go": ("the", ""),
    "lift": ("a", ""),
    "position": ("a", "a"),
    "colour": ("the", ""),
    "existence": ("a", ""),
    "count": ("", ""),
}
"""Probe kind -> the articles of X and Y in its fixed wording ("" for none: "how many ducks")."""


def fixed_wording(instruction: Instruction) -> str:
    """Returns the paper's fixed wording of a probe instruction ("lift an orange duck").

    The paper's probes say one sentence per task (appendix "Scripted Probe Tasks"): "Go near the X",
    "Lift an X", "Put an X near a Y", "What colour is the X", "Is there an X in the room", "How many X are
    there in the room". These are the first templates of `TEMPLATES`, filled with each type's usual name
    (the first of `sim.lexicon.name_options`), its colour when the Ref has one (the held-out "orange
    duck"), in lower case with a question mark as `render` writes them. No generator: the words are a
    function of the instruction. ValueError names a kind or Ref the probes never make.
    """
    if not isinstance(instruction, Instruction):
        raise ValueError(f"instruction: {type(instruction).__name__}; expected an Instruction")
    if instruction.kind not in PROBE_ARTICLES:
        raise ValueError(
            f"Instruction.kind: {instruction.kind!r} has no fixed probe wording; allowed: {tuple(PROBE_ARTICLES)}"
        )
    _check_slots(instruction)
    kind = instruction.kind
    x_article, y_article = PROBE_ARTICLES[kind]
    slots = {"X": _fixed_ref(instruction.target, "target", x_article, plural=kind == "count")}
    if instruction.reference is not None:
        slots["Y"] = _fixed_ref(instruction.reference, "reference", y_article, plural=False)
    text = TEMPLATES[kind][0].format(**slots)
    return text + ("?" if instruction.is_question else "")


def _fixed_ref(ref: Ref, field: str, article: str, plural: bool) -> str:
    """Returns "[article] [colour] name" for a probe's Ref (a type, maybe a colour, nothing else)."""
    if ref.type is None or ref.not_colour is not None or ref.anchor is not None:
        raise ValueError(
            f"Instruction.{field}: {ref!r}; a fixed probe wording names a type and at most a colour "
            "(no type=None, not_colour or anchor)"
        )
    name = name_options(ref, plural=plural)[0]
    if article == "a" and name == name_options(ref, plural=True)[0]:
        article = ""  # a plural-only name takes no "a": "lift headphones"
    words = [w for w in (ref.colour, name) if w]
    if article == "a" and words[0][0] in "aeiou":
        article = "an"  # by the first letter: every catalogue colour and name sounds as it is spelled
    return " ".join([article, *words] if article else words)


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
                for piece in re.split(r"(\{[XYLPA]\})", template):
                    if re.fullmatch(r"\{[XYLPA]\}", piece):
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
        if found is None:
            found = _parse_pair(tuple(stripped), text)
        return found
    except RecursionError:  # pragma: no cover - bounded by PARSE_MAX_WORDS and the anchor depth
        return None


_PAIR_OPENINGS = tuple(
    sorted({tuple(language.normalise(a)) for a, _ in PAIR_CONNECTORS}, key=len, reverse=True)
)
_PAIR_SPLITS = tuple(
    sorted({tuple(language.normalise(b)) for _, b in PAIR_CONNECTORS}, key=len, reverse=True)
)


def _parse_pair(words: tuple[str, ...], text: str) -> tuple[Instruction, str] | None:
    """Returns "do X then Y" as a two_in_a_row instruction when both parts parse as single games."""
    for opening in _PAIR_OPENINGS:
        if words[: len(opening)] != opening:
            continue
        body = words[len(opening) :]
        for split in _PAIR_SPLITS:
            for k in range(1, len(body) - len(split)):
                if body[k : k + len(split)] != split:
                    continue
                parts = (body[:k], body[k + len(split) :])
                found = [_parse_words(tuple(_strip_fillers(list(p))), " ".join(p)) for p in parts]
                if all(f is not None and f[0].kind not in ("two_in_a_row", "freestyle") for f in found):
                    steps = tuple(f[0] for f in found)
                    return Instruction("two_in_a_row", steps=steps, text=text), "{first} then {second}"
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
    elif item == "{A}":
        for arrangement, phrase in ARRANGEMENT_PHRASE_WORDS:
            if words[i : i + len(phrase)] == phrase:
                slots[item] = arrangement
                yield from _match(items, k + 1, words, i + len(phrase), slots, first_len)
        slots.pop(item, None)
    elif i < len(words) and words[i] == item:
        yield from _match(items, k + 1, words, i + 1, slots, first_len)


def _build(kind: str, slots: dict, text: str) -> Instruction | None:
    target, reference = slots.get("{X}"), slots.get("{Y}")
    movers = ("lift", "bring", "position", "put_on", "put_under", "touch", "row", "push", "arrange")
    if kind in movers + ("describe_location", "freestyle"):
        for ref in (target, *slots.get("{L}", ()), *((reference,) if kind == "push" else ())):
            if ref is not None and ref.category != "object":
                return None  # only small objects move (and are asked about where they are)
    if kind == "row":
        if len(slots["{L}"]) < 3:
            return None
        return Instruction(kind, members=tuple(slots["{L}"]), text=text)
    if kind == "arrange":
        lo, hi = ARRANGEMENT_MEMBERS[slots["{A}"]]
        if not lo <= len(slots["{L}"]) <= hi:
            return None
        return Instruction(kind, members=tuple(slots["{L}"]), arrangement=slots["{A}"], text=text)
    if kind == "push" and reference == Ref("object"):
        reference = None  # "with something", "another toy": any other object
    if kind == "position_yourself":
        return Instruction(kind, relation=slots["{P}"], text=text)
    return Instruction(kind, target=target, reference=reference, text=text)


def _noun_phrase_lists(words, i):
    """Yields (refs, end) for "NP and NP" and "NP, NP and NP" lists of two or more noun phrases."""

    def rest(j, acc):
        for ref, k in _noun_phrases(words, j):
            if len(acc) >= 2 and k > 0:
                yield acc + [ref], k
            yield from rest(k, acc + [ref])
            if k < len(words) and words[k] == "and":
                for last, m in _noun_phrases(words, k + 1):
                    yield acc + [ref, last], m

    seen = set()
    for refs, end in rest(i, []):
        if len(refs) >= 2 and (tuple(refs), end) not in seen:
            seen.add((tuple(refs), end))
            yield refs, end


POSITION_PHRASE_WORDS: tuple[tuple[str, tuple[str, ...]], ...] = tuple(
    (relation, tuple(language.normalise(p)))
    for relation, phrases in POSITION_PHRASES.items()
    for p in phrases
)
ARRANGEMENT_PHRASE_WORDS: tuple[tuple[str, tuple[str, ...]], ...] = tuple(
    (arrangement, tuple(language.normalise(p)))
    for arrangement, phrases in ARRANGEMENT_PHRASES.items()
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
