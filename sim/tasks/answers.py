"""Reads a spoken answer: a colour, yes/no, or a number (interim scorer until `sim.phrasing.parse_answer`).

Lenient the way a human judge is: lower-cased, punctuation stripped, only the first 16 words read (the
paper's preprocessing truncates utterances to 16 tokens, appendix "Text Preprocessing"), and a word within
a small typo of an answer word counts as that word ("yelow" -> yellow). The first answer word wins:
"yellow, not red" answers yellow. Never raises: any string (empty, emoji, 10,000 characters) gives a value
or None.
"""

from __future__ import annotations

import difflib
import re
import unicodedata

from sim.catalogue import OBJECT_COLOURS

MAX_WORDS = 16
"""Words read from an answer (paper, appendix "Text Preprocessing": 16 tokens)."""
TYPO_CUTOFF = 0.85
"""`difflib` similarity at which a word counts as an answer word ("yelow" 0.91, "thre" 0.89; "there" is
0.80 from three, so it stays itself)."""
NOT_TYPOS = frozenset({"for", "read", "thee", "tree"})
"""Ordinary words close enough to an answer word to be misread ("for" -> four, "read" -> red)."""

NUMBERS = {"zero": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5}
NUMBERS |= {"six": 6, "seven": 7, "eight": 8, "nine": 9, "ten": 10}
"""Number words; the Count probe's answers are 0-5 (paper), the rest are read so they can be wrong."""
NONE_WORDS = frozenset({"none", "no", "nothing", "nil"})
"""Words that answer a count with 0 when no number is said ("there are none")."""
YES_WORDS = frozenset({"yes", "yeah", "yep", "yup", "yea", "affirmative", "sure", "correct", "true"})
NO_WORDS = frozenset({"no", "nope", "nah", "negative", "not", "isnt", "arent", "none", "false"})
ANSWER_KINDS = ("colour", "existence", "count")


def words_of(text: object) -> list[str]:
    """Returns the first 16 lower-case words of a text, punctuation removed (non-strings give [])."""
    if not isinstance(text, str):
        return []
    head = text[: 64 * MAX_WORDS]  # enough for 16 words; keeps 10,000-character answers cheap
    head = unicodedata.normalize("NFKC", head).lower()
    head = re.sub(r"[^\w\s]|_", "", head)  # "isn't" -> "isnt", emoji vanish
    return head.split()[:MAX_WORDS]


def _closest(word: str, vocabulary) -> str | None:
    if word in vocabulary:
        return word
    if len(word) < 3 or word in NOT_TYPOS:  # "re" is too short to be a typo of red rather than noise
        return None
    close = difflib.get_close_matches(word, sorted(vocabulary), n=1, cutoff=TYPO_CUTOFF)
    return close[0] if close else None


def parse_answer(kind: str, text: object) -> str | bool | int | None:
    """Returns the answer a text gives to a question kind (colour name, bool, int), or None if it gives none."""
    if kind not in ANSWER_KINDS:
        raise ValueError(f"parse_answer kind: {kind!r}; allowed: {ANSWER_KINDS}")
    words = words_of(text)
    if kind == "colour":
        for w in words:
            colour = _closest(w, OBJECT_COLOURS)
            if colour is not None:
                return colour
        return None
    if kind == "existence":
        for w in words:
            if w in YES_WORDS or w in NO_WORDS:  # exact first: "no" must not be read as a typo of anything
                return w in YES_WORDS
            close = _closest(w, YES_WORDS | NO_WORDS)
            if close is not None:
                return close in YES_WORDS
        return None
    # Exact numbers first, so "none" is not read as a typo of "one" and "no, two" answers 2.
    for w in words:
        if w.isascii() and w.isdigit():
            return int(w) if len(w) <= 6 else None  # a thousand digits is no count
        if w in NUMBERS:
            return NUMBERS[w]
    if any(w in NONE_WORDS for w in words):
        return 0
    for w in words:
        number = _closest(w, NUMBERS)
        if number is not None:
            return NUMBERS[number]
    return None
