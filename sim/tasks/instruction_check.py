"""`instruction_check`: the task check of something a setter said in a room, or why there is none.

The one place words (or a parsed `Instruction`) become a judge, for every caller: the live server
(`agent_server.live_session`), the annotation episodes (`training.annotation.InstructionJudge`) and the
scripted setter (`sim.scripted.setter`). Which utterance is judged, from which step and at what control
rate are each caller's own choice and are passed in: the live session tries each setter line until one
builds a check, the annotation judge takes only the setter's first utterance, the scripted setter judges
the instruction it chose itself.
"""

from __future__ import annotations

from dataclasses import dataclass

from sim.instructions import Instruction
from sim.phrasing import parse
from sim.scene import SceneState
from sim.tasks.base import Task
from sim.tasks.builder import task_for


@dataclass(frozen=True)
class InstructionCheck:
    """What the task check makes of one utterance: its instruction and judge, or why it has none."""

    instruction: Instruction | None
    """The instruction the words give (None: they give none the parser can read)."""
    task: Task | None
    """The judge of `instruction` in this room (None: no instruction, or the room cannot judge it)."""
    problem: str
    """Why there is no judge, in words ("no instruction in 'hello'", or the builder's reason, "lift
    instruction: no object 'rubber duck' in this room (...)"); "" when there is one."""


def instruction_check(
    scene: SceneState, said: str | Instruction, *, action_step: int, control_hz: int
) -> InstructionCheck:
    """Returns the check of `said` (words, parsed here, or an `Instruction`) in the room of `scene`.

    `action_step` is the step whose action carries the words (the transcript shows them one step later,
    `sim.tasks.base`): the task's `delay_steps`. `control_hz` turns its time limit into steps. References
    are resolved against `scene` as it is now (`sim.tasks.task_for`).
    """
    instruction = said if isinstance(said, Instruction) else parse(said)
    if instruction is None:
        return InstructionCheck(None, None, f"no instruction in {said!r}")
    try:
        task = task_for(scene, instruction, delay_steps=action_step, control_hz=control_hz)
    except ValueError as exc:
        return InstructionCheck(instruction, None, str(exc))
    return InstructionCheck(instruction, task, "")
