"""A solver's spoken answers: words from values (`answer_text`) and values from words (`parse_answer`).

The canonical forms are a catalogue colour name, "yes"/"no" and number words ("zero".."ten"); the reader also
takes digits ("3"), a few synonyms ("aqua", "yeah", "none") and small typos. The first answer word wins:
"yellow, not red" answers yellow (the convention of `sim.tasks`' scorer). Re-exported by `sim.phrasing`.
"""

from __future__ import annotations

import difflib

import numpy as np

from sim import language
from sim.lexicon import COLOUR_WORDS, NUMBER_WORDS


def _choice(rng: np.random.Generator, options):
    return options[int(rng.integers(len(options)))]


ANSWER_KINDS = ("colour", "existence", "count")
_YES = frozenset({"yes", "yeah", "yep", "yup", "yea", "sure", "correct"})
_NO = frozenset({"no", "nope", "nah", "not", "isnt", "arent", "none"})
_NONE = frozenset({"none", "no", "nothing", "nil"})
_ANSWER_WORDS = sorted(set(COLOUR_WORDS) | _YES | _NO | set(NUMBER_WORDS))
_NOT_TYPOS = frozenset({"for", "read", "thee", "tree", "there", "then", "the"})
ANSWER_TYPO_CUTOFF = 0.85
"""`difflib` ratio at which an unknown word counts as an answer word in `parse_answer`."""


def answer_word(kind: str, value) -> str:
    """Returns the one canonical word of an answer: a colour name, "yes"/"no" or a number word."""
    if kind == "colour":
        if value not in COLOUR_WORDS.values():
            raise ValueError(f"value: {value!r}; a colour answer needs a catalogue colour")
        return value
    if kind == "existence":
        if not isinstance(value, bool | np.bool_):
            raise ValueError(f"value: {value!r}; an existence answer needs a bool")
        return "yes" if value else "no"
    if kind == "count":
        if (
            isinstance(value, bool)
            or not isinstance(value, int | np.integer)
            or not 0 <= value < len(NUMBER_WORDS)
        ):
            raise ValueError(f"value: {value!r}; a count answer needs an int in 0..{len(NUMBER_WORDS) - 1}")
        return NUMBER_WORDS[int(value)]
    raise ValueError(f"kind: {kind!r}; allowed: {ANSWER_KINDS}")


def answer_text(kind: str, value, rng: np.random.Generator) -> str:
    """Returns a solver's answer in words: `answer_word`'s word alone or in a phrase ("it is red", "yes
    there is", "there are three"), one draw of `rng` either way."""
    word = answer_word(kind, value)
    if kind == "colour":
        forms = ("{}", "{}", "it is {}", "its {}")
    elif kind == "existence":
        forms = ("{}", "{}", "{} there is" if value else "{} there isnt")
    else:
        forms = ("{}", "{}", "there are {}" if value != 1 else "there is {}")
    return _choice(rng, forms).format(word)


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
