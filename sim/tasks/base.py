"""`Task` and `Verdict`: what every task shares (the instruction, its random delay, its time limit).

A task is plain data and a pure judge: `check(scene)` looks at one `SceneState` (positions, what is held,
contacts, the transcript) and says whether the episode is still running, won or lost. Call it on every
step's scene: some rules ("lifting a non-X scores 0") are about any moment, not the last one.

Timing (paper, appendix "Scripted Probe Tasks"): the setter gives the instruction after a random delay of
up to 10 s. The setter says it in its action on the step where `world.step_count == delay_steps`, so it
appears in the transcript at `instruction_step = delay_steps + 1`. Nothing counts before then. The time
limit runs from the instruction (the paper is ambiguous about whether the delay is inside the 30 s / 2 min;
counting from the instruction gives every episode the full time to act): the task is lost at
`deadline_step = instruction_step + round(time_limit_s * control_hz)` unless it was won by then.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from sim.instructions import Instruction
from sim.scene import SceneState

MAX_DELAY_S = 10.0
"""Longest random delay before the instruction (paper, appendix "Scripted Probe Tasks")."""
GO_TIME_LIMIT_S = 30.0
"""Go: 30 s to get within 1 m of the target (paper, appendix "Scripted Probe Tasks")."""
TIME_LIMIT_S = 120.0
"""Lift, Position and the three questions: 2 min (paper, appendix "Scripted Probe Tasks"); also our
default for the other language games, the paper's episode limit."""
LIFT_HEIGHT_M = 1.0
"""Lift: the object must be higher than 1 m (paper, appendix "Scripted Probe Tasks")."""
CONTROL_HZ = 30
"""Observation steps per second (`SimConfig.control_hz`)."""


@dataclass(frozen=True)
class Verdict:
    """Where an episode stands after one step."""

    done: bool
    """True once the episode is over (won, lost or timed out)."""
    success: bool | None
    """True for a win, False for a loss, None while still running."""
    reason: str
    """Why, in words ("rubber duck (object:3) held at 1.21 m", "time limit 30 s reached")."""


def pending(reason: str = "running") -> Verdict:
    """Returns the verdict of an episode still running."""
    return Verdict(False, None, reason)


def won(reason: str) -> Verdict:
    """Returns a winning verdict."""
    return Verdict(True, True, reason)


def lost(reason: str) -> Verdict:
    """Returns a losing verdict."""
    return Verdict(True, False, reason)


@dataclass(frozen=True, kw_only=True)
class Task:
    """A judged episode: an instruction, when it is given and how long the solver has."""

    instruction: Instruction
    """What the setter asks for (with `text=""`: the setter renders the words)."""
    time_limit_s: float
    """Seconds the solver has, counted from the instruction."""
    delay_steps: int = 0
    """Steps before the setter speaks (the paper's random delay of up to 10 s, drawn at setup)."""
    control_hz: int = CONTROL_HZ
    """Observation steps per second, to turn `time_limit_s` into steps."""

    name: ClassVar[str] = "task"
    """The task's name in results ("go", "lift", ...): its instruction kind."""

    def __post_init__(self) -> None:
        if not isinstance(self.instruction, Instruction):
            raise ValueError(
                f"{type(self).__name__}.instruction: need an Instruction, got {self.instruction!r}"
            )
        if not self.time_limit_s > 0:
            raise ValueError(f"{type(self).__name__}.time_limit_s: {self.time_limit_s!r}; need > 0 seconds")
        if (
            isinstance(self.delay_steps, bool)
            or not isinstance(self.delay_steps, int)
            or self.delay_steps < 0
        ):
            raise ValueError(f"{type(self).__name__}.delay_steps: {self.delay_steps!r}; need an int >= 0")
        if not isinstance(self.control_hz, int) or self.control_hz <= 0:
            raise ValueError(f"{type(self).__name__}.control_hz: {self.control_hz!r}; need an int > 0")

    @property
    def instruction_step(self) -> int:
        """Returns the transcript step of the instruction (said when `step_count == delay_steps`)."""
        return self.delay_steps + 1

    @property
    def deadline_step(self) -> int:
        """Returns the step at which an episode not yet won is lost."""
        return self.instruction_step + round(self.time_limit_s * self.control_hz)

    def check(self, scene: SceneState) -> Verdict:
        """Returns the verdict on the episode as of this scene: pending, won or lost."""
        if scene.step < self.instruction_step:
            return pending("waiting for the instruction")
        verdict = self._judge(scene)
        if verdict.done:
            return verdict
        if scene.step >= self.deadline_step:
            return lost(f"time limit {self.time_limit_s:g} s reached ({verdict.reason})")
        return verdict

    def _judge(self, scene: SceneState) -> Verdict:
        """Returns the verdict ignoring the time limit (subclasses decide)."""
        raise NotImplementedError


def solver_answer(task: Task, scene: SceneState) -> str | None:
    """Returns the solver's first utterance after hearing the instruction, or None if it has not spoken."""
    for step, role, text in scene.transcript:
        # Strictly after: words said in the instruction's own step were chosen before hearing it.
        if role == "solver" and step > task.instruction_step:
            return text
    return None
