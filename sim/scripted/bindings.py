"""The scripted players' links to words (`sim.phrasing`) and judges (`sim.tasks`), in one place.

Imported at the top: a broken `sim.phrasing` or `sim.tasks` is an import error here, never a player that
silently parses nothing or an episode that nothing judges.
"""

from __future__ import annotations

from sim import phrasing
from sim.instructions import Instruction
from sim.tasks import task_for as _task_for


def parse(text: str) -> Instruction | None:
    """Returns the instruction some words give, or None when they give none."""
    return phrasing.parse(text)


def render(instruction: Instruction, rng, modifier: str | None) -> str:
    """Returns the words a setter says for an instruction."""
    return phrasing.render(instruction, rng, modifier)


def answer_text(kind: str, value, rng) -> str:
    """Returns the words answering a question: a colour, yes/no or a number."""
    return phrasing.answer_text(kind, value, rng)


def task_for(scene, instruction: Instruction, delay_steps: int = 0):
    """Returns the judge of an instruction said at step `delay_steps` (a `sim.tasks` task)."""
    return _task_for(scene, instruction, delay_steps=delay_steps)
