"""Do two things in a row: an ordered pair of judged games, the second completed after the first.

The paper names the prompt and nothing more (its full text in `sim.prompts` is ours, and so is this rule).
Each part is judged by its own task (`task_for` of each step), with its own rules and time limit: the first
from the instruction, the second from the step after the first was won (so the second must be completed
after the first: a state that already held when the first was done does not count until it holds on a
later step). Both within the pair's limit, the paper's 2-minute episode by default.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

from sim.scene import SceneState
from sim.tasks.base import Task, Verdict, lost, pending, won


@dataclass
class Progress:
    """What a `TwoInARow` judge remembers between steps."""

    first_done_step: int | None = None
    """The step at which the first part was won, once it was."""


@dataclass(frozen=True, kw_only=True)
class TwoInARow(Task):
    """Do X, then Y: X won by its own rules, then Y won by its own on a later step; losing either loses.

    The one judge with memory: whether the first part is done is history, not state, so `check` remembers
    the step it was won (`progress`); call it on every step in order, as every judge is called. `advance`
    is the same rule as a pure function of that memory.
    """

    first: Task
    """The judge of the first part (built with this task's delay)."""
    second: Task
    """The judge of the second part; its delay is set to the first part's winning step when judged."""
    progress: Progress = field(default_factory=Progress, init=False, compare=False, repr=False)
    """Memory of `check` (one judge per episode: `task_for` builds a fresh one)."""

    name: ClassVar[str] = "two_in_a_row"

    def __post_init__(self) -> None:
        super().__post_init__()
        for part in ("first", "second"):
            if not isinstance(getattr(self, part), Task) or isinstance(getattr(self, part), TwoInARow):
                raise ValueError(f"TwoInARow.{part}: {getattr(self, part)!r}; need a single game's Task")

    def advance(self, first_done_step: int | None, scene: SceneState) -> tuple[int | None, Verdict]:
        """Returns (the first part's winning step, the verdict) after a scene, given the step so far."""
        if first_done_step is None:
            verdict = self.first.check(scene)
            if not verdict.done:
                return None, pending(f"first part: {verdict.reason}")
            if not verdict.success:
                return None, lost(f"first part: {verdict.reason}")
            return scene.step, pending(f"first part done at step {scene.step} ({verdict.reason})")
        second = dataclasses.replace(self.second, delay_steps=first_done_step)
        verdict = second.check(scene)
        if not verdict.done:
            return first_done_step, pending(f"first part done; second: {verdict.reason}")
        if not verdict.success:
            return first_done_step, lost(f"second part: {verdict.reason}")
        return first_done_step, won(f"first part done at step {first_done_step}, then {verdict.reason}")

    def _judge(self, scene: SceneState) -> Verdict:
        self.progress.first_done_step, verdict = self.advance(self.progress.first_done_step, scene)
        return verdict
