"""Text preprocessing: the paper's tokeniser, typo correction and 16-token ids (appendix "Text Preprocessing").

Every string a player types or hears goes through `normalise`: lower-case, split on whitespace, strip
punctuation, then per word (1) a vocabulary word is kept; (2) a concatenation of two vocabulary words is
split into both; (3) a word in the typo table is replaced by its correction (which may be several words);
(4) a `difflib` close match (cutoff 0.5) replaces it; otherwise it becomes "<unk>". `encode` maps the words
to ids, padded or truncated to 16.

Ids: 0 is padding ("<pad>"), 1 is unknown ("<unk>"), then the paper's 551 vocabulary words (vocab.txt, in
file order) from id 2, then `APPENDED_WORDS` in the order listed there. Appending only ever adds ids at the
end, so ids of existing words never change.

Bounded work: `normalise` stops once it has `max_words` words (text after that cannot reach the 16 ids
`encode` keeps), and a word longer than three times the longest vocabulary word can neither split into two
vocabulary words nor reach difflib's 0.5 ratio (ratio <= 2 * min / (len_a + len_b)), so it is "<unk>" without
a search. `normalise` and `encode` never raise on any string.
"""

from __future__ import annotations

import difflib
import string
import unicodedata
from functools import lru_cache
from importlib import resources

import numpy as np

PAD = "<pad>"
UNK = "<unk>"
PAD_ID = 0
UNK_ID = 1
MAX_TOKENS = 16
"""Ids per text input (paper: "truncated or padded to a set length of 16 total integers")."""
MAX_WORDS = 64
"""Words `normalise` returns at most by default; the agent sees only the first 16 anyway."""
DIFFLIB_CUTOFF = 0.5
"""The paper's closeness threshold for `difflib.get_close_matches`."""

APPENDED_WORDS: tuple[str, ...] = (
    # Numbers: answers to Count range over zero..five (paper, "Scripted Probe Tasks"); one..five are in
    # vocab.txt and the typo table maps digits 1-5 to words, but nothing spells zero.
    "zero",
    # Template words of `sim.phrasing` that the paper's vocabulary lacks.
    "carry",
    "raise",
)
"""Words our scripted instructions and answers need beyond vocab.txt, in id order (ids 553, 554, ...).

Every catalogue type word and colour is already in vocab.txt (tests check this); add new words at the end
only, never in between, so that recorded ids stay valid.
"""


def _read(name: str) -> str:
    return resources.files("sim").joinpath(f"data/{name}").read_text(encoding="utf-8")


PAPER_VOCAB: tuple[str, ...] = tuple(w for w in _read("vocab.txt").split("\n") if w)
"""The paper's 551 vocabulary words, in file order."""

VOCAB: tuple[str, ...] = (PAD, UNK, *PAPER_VOCAB, *APPENDED_WORDS)
"""Every token, indexed by id."""

_WORD_IDS: dict[str, int] = {w: i for i, w in enumerate(VOCAB)}
assert len(_WORD_IDS) == len(VOCAB), "APPENDED_WORDS repeats a vocabulary word"
_WORDS: frozenset[str] = frozenset(VOCAB[2:])
_WORD_LIST: list[str] = list(VOCAB[2:])
_LONGEST = max(len(w) for w in _WORDS)
_ASCII_PUNCTUATION = frozenset(string.punctuation)


def strip_punctuation(word: str) -> str:
    """Returns a word without ASCII or Unicode punctuation ("isn't" -> "isnt", "duck?" -> "duck")."""
    return "".join(
        c
        for c in word
        if c not in _ASCII_PUNCTUATION and (c.isascii() or not unicodedata.category(c).startswith("P"))
    )


def _load_typos() -> dict[str, tuple[str, ...]]:
    # Some keys carry punctuation ("in-front", "bed-"); words are stripped before lookup, so strip the keys
    # the same way (first entry wins on a collision).
    table: dict[str, tuple[str, ...]] = {}
    for line in _read("typos.tsv").split("\n")[1:]:
        if not line:
            continue
        typo, _, correction = line.partition("\t")
        key = strip_punctuation(typo.lower())
        if key and key not in table:
            table[key] = tuple(correction.split())
    return table


TYPOS: dict[str, tuple[str, ...]] = _load_typos()
"""The paper's typo table (typos.tsv, 2,008 entries): word -> corrected words."""


@lru_cache(maxsize=1 << 16)
def correct_word(word: str, fuzzy: bool = True) -> tuple[str, ...]:
    """Returns the vocabulary words one stripped, lower-case word stands for (steps 1-4; "<unk>" if none).

    `fuzzy=False` skips step 4 (difflib), for readers that must not guess ("read" is not red).
    """
    if word in _WORDS:
        return (word,)
    if len(word) > 3 * _LONGEST and word not in TYPOS:
        return (UNK,)
    split = _split_concatenation(word)
    if split is not None:
        return split
    if word in TYPOS:
        # A correction word outside the vocabulary has no id: it becomes "<unk>".
        return tuple(w if w in _WORDS else UNK for w in TYPOS[word]) or (UNK,)
    if not fuzzy:
        return (UNK,)
    close = difflib.get_close_matches(word, _WORD_LIST, n=1, cutoff=DIFFLIB_CUTOFF)
    return (close[0],) if close else (UNK,)


def _split_concatenation(word: str) -> tuple[str, str] | None:
    # Of several splits ("atop" = "a"+"top" = "at"+"op"), prefer the most balanced one so that one-letter
    # words ("a", "i") do not swallow prefixes; ties go to the earlier split.
    best = None
    for i in range(1, len(word)):
        left, right = word[:i], word[i:]
        if left in _WORDS and right in _WORDS:
            score = min(len(left), len(right))
            if best is None or score > best[0]:
                best = (score, (left, right))
    return None if best is None else best[1]


def normalise(text: str, max_words: int = MAX_WORDS) -> list[str]:
    """Returns the corrected vocabulary words of a text (at most `max_words`; "<unk>" for unknown words)."""
    if not isinstance(text, str):
        return []
    words: list[str] = []
    for raw in text.lower().split():
        if len(words) >= max_words:
            break
        if raw == UNK:  # our own decode output stays unknown, so encode(decode(ids)) == ids
            words.append(UNK)
            continue
        word = strip_punctuation(raw)
        if word:
            words.extend(correct_word(word))
    return words[:max_words]


def heard_as(text: str, max_words: int = MAX_TOKENS) -> str:
    """Returns the words of `normalise(text)` that a policy reads (the first `max_words`), an unknown word
    shown as `<unk:typed>` so a person sees which word was not understood; never raises."""
    if not isinstance(text, str):
        return ""
    out: list[str] = []
    for raw in text.lower().split():
        word = strip_punctuation(raw)
        if not word:
            continue
        out.extend(w if w != UNK else f"{UNK[:-1]}:{word}>" for w in correct_word(word))
        if len(out) >= max_words:
            break
    return " ".join(out[:max_words])


def word_id(word: str) -> int:
    """Returns the id of a vocabulary word, or UNK_ID."""
    return _WORD_IDS.get(word, UNK_ID)


def encode(text: str, length: int = MAX_TOKENS) -> np.ndarray:
    """Returns the ids of a text, padded with PAD_ID or truncated to `length`: int32 (length,)."""
    if isinstance(length, bool) or not isinstance(length, int) or length < 1:
        raise ValueError(f"length: {length!r}; must be a positive int (the paper uses {MAX_TOKENS})")
    ids = np.full(length, PAD_ID, dtype=np.int32)
    words = normalise(text, max_words=length)
    ids[: len(words)] = [word_id(w) for w in words]
    return ids


def decode(ids) -> str:
    """Returns the words of ids joined by spaces, padding left out ("<unk>" for unknown words)."""
    array = np.asarray(ids)
    if array.ndim != 1 or not np.issubdtype(array.dtype, np.integer) and array.size:
        raise ValueError(f"ids: shape {array.shape} dtype {array.dtype}; expected a 1-D integer sequence")
    bad = [int(i) for i in array if not 0 <= int(i) < len(VOCAB)]
    if bad:
        raise ValueError(f"ids: {bad[:5]} out of range; allowed 0..{len(VOCAB) - 1}")
    return " ".join(VOCAB[int(i)] for i in array if int(i) != PAD_ID)
