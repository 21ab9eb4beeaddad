"""The scripted players' links to words (`sim.phrasing`) and judges (`sim.tasks`), in one place.

Imported at the top: a broken `sim.phrasing` or `sim.tasks` is an import error here, never a player that
silently parses nothing or an episode that nothing judges.
"""

from __future__ import annotations

from sim import phrasing
from sim.instructions import Instruction
from sim.scene import SceneState
from sim.tasks import InstructionCheck
from sim.tasks import instruction_check as _instruction_check
from sim.tasks.base import CONTROL_HZ


def parse(text: str) -> Instruction | None:
    """Returns the instruction some words give, or None when they give none."""
    return phrasing.parse(text)


def render(instruction: Instruction, rng, modifier: str | None) -> str:
    """Returns the words a setter says for an instruction."""
    return phrasing.render(instruction, rng, modifier)


def answer_text(kind: str, value, rng) -> str:
    """Returns the words answering a question: a colour, yes/no or a number."""
    return phrasing.answer_text(kind, value, rng)


def instruction_check(scene: SceneState, instruction: Instruction, action_step: int) -> InstructionCheck:
    """Returns the check of an instruction said in the action of step `action_step`
    (`sim.tasks.instruction_check`), at the tasks' default control rate."""
    return _instruction_check(scene, instruction, action_step=action_step, control_hz=CONTROL_HZ)
