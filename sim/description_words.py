"""What a solver says it sees and where a thing is: the things and relations a text names, and texts from them.

Shared by the judges of "say what you see" and "describe location" (`sim.tasks.descriptions`) and the
scripted solver, so the words it says and the verdict on them cannot drift apart (as `sim.answer_words`
does for the three questions). Reading follows the paper's preprocessing (appendix "Text Preprocessing"):
`language.normalise` (typos corrected, plurals singular), the first 16 words. A thing is a catalogue name
or synonym (`sim.lexicon.NOUNS`), longest first, with a colour word right before it (shape and size words
between are read past); "thing", "toy" and the like name nothing. A relation is one of the anchor phrases
(`sim.lexicon.RELATION_PHRASES_PARSED`: on, on top of, in, inside, under, underneath, beneath, near, next
to, close to, beside, by) followed by a thing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim import language
from sim.lexicon import COLOUR_WORDS, DETERMINERS, IGNORED_ADJECTIVES, NOUNS, RELATION_PHRASES_PARSED

_LONGEST_NOUN = max(len(k) for k in NOUNS)
_RELATION_WORDS = sorted(
    (
        (relation, tuple(language.normalise(p)))
        for relation, phrases in RELATION_PHRASES_PARSED.items()
        for p in phrases
    ),
    key=lambda rp: -len(rp[1]),  # "on top of" before "on"
)


@dataclass(frozen=True)
class Named:
    """A thing a text names: a Ref category and type, and the colour said right before it."""

    category: str
    """"object", "furniture" or "landmark"."""
    type: str
    """Catalogue type ("rubber duck") or landmark kind ("door")."""
    colour: str | None = None
    """The colour word before the name, or None."""


def _words(text: str) -> tuple[str, ...]:
    if not isinstance(text, str):
        return ()
    return tuple(language.normalise(text, max_words=language.MAX_TOKENS))


def _thing_at(words: tuple[str, ...], i: int) -> tuple[Named, int] | None:
    """Returns the thing named from words[i] (after determiners and adjectives) and where it ends."""
    j, colour = i, None
    if j < len(words) and words[j] in DETERMINERS:
        j += 1
    while j < len(words) and (words[j] in COLOUR_WORDS or words[j] in IGNORED_ADJECTIVES):
        if words[j] in COLOUR_WORDS:
            colour = COLOUR_WORDS[words[j]]
        j += 1
    for length in range(_LONGEST_NOUN, 0, -1):
        head = words[j : j + length]
        if len(head) == length and head in NOUNS:
            category, type_ = NOUNS[head]
            return Named(category, type_, colour), j + length
    return None


def named_things(text: str) -> tuple[Named, ...]:
    """Returns every thing a text names, in order ("i see a red duck and a bed" -> duck (red), bed)."""
    words, out, i = _words(text), [], 0
    while i < len(words):
        found = _thing_at(words, i)
        if found is None:
            i += 1
            continue
        out.append(found[0])
        i = found[1]
    return tuple(out)


def stated_relations(text: str) -> tuple[tuple[str, Named], ...]:
    """Returns every (relation, landmark) a text states ("it is on the red table" -> ("on", table (red)))."""
    words, out, i = _words(text), [], 0
    while i < len(words):
        for relation, phrase in _RELATION_WORDS:
            if words[i : i + len(phrase)] == phrase:
                found = _thing_at(words, i + len(phrase))
                if found is not None:
                    out.append((relation, found[0]))
                    i = found[1]
                    break
        else:
            i += 1
    return tuple(out)


def _choice(rng: np.random.Generator, options):
    return options[int(rng.integers(len(options)))]


def _phrase(name: str, colour: str | None, article: str) -> str:
    words = [w for w in (colour, name) if w]
    if article == "a" and words[0][0] in "aeiou":
        article = "an"
    return " ".join([article, *words])


def seen_text(things: list[tuple[str, str | None]], rng: np.random.Generator) -> str:
    """Returns a solver's answer to "what do you see" naming things as (name, colour or None), 1 to 3."""
    if not 1 <= len(things) <= 3:
        raise ValueError(f"things: {len(things)} named; say what you see names 1 to 3")
    parts = [_phrase(name, colour, "a") for name, colour in things]
    listed = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return _choice(rng, ("i see {}", "i can see {}", "{}", "i am looking at {}")).format(listed)


def location_text(relation_words: str, name: str, colour: str | None, rng: np.random.Generator) -> str:
    """Returns a solver's answer to "where is X": "it is on the red table", "next to the door"."""
    where = f"{relation_words} {_phrase(name, colour, 'the')}"
    return _choice(rng, ("it is {}", "its {}", "{}", "it is {}")).format(where)
