"""How the judges read a spoken answer: `sim.answer_words.parse_answer`, the same reading the scripted
players use, so the words a solver says and the verdict on them cannot drift apart.

It lower-cases, strips punctuation, reads the first 16 words (paper, appendix "Text Preprocessing") and
lets the first answer word win; typos are corrected with the paper's typo table ("yelow" -> yellow,
"tow" -> two). It never raises on any text; a bad kind is a ValueError.
"""

from __future__ import annotations

from sim.answer_words import ANSWER_KINDS, parse_answer

__all__ = ["ANSWER_KINDS", "parse_answer"]
