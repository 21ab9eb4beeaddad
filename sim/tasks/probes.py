"""The paper's six scripted probe tasks as judges (appendix "Scripted Probe Tasks").

Three instructions (`Go`, `Lift`, `Position`) judged from positions, three questions (`Colour`,
`Existence`, `Count`) judged from the solver's first utterance after the question. Which entities count as
X and Y is fixed when the task is built (keys into the room, from `sim.relations.matches` on the initial
scene), so "the duck on the table" stays the same duck once it has been picked up.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from sim.relations import NEAR_M, distance_to, entity, is_near
from sim.scene import SceneState
from sim.tasks.answers import parse_answer
from sim.tasks.base import LIFT_HEIGHT_M, Task, Verdict, lost, pending, solver_answer, won


def _describe(scene: SceneState, key: str) -> str:
    e = entity(scene, key)
    return f"{getattr(e, 'type', getattr(e, 'kind', key))} ({key})"


@dataclass(frozen=True, kw_only=True)
class Go(Task):
    """Go near the X: the solver within 1 m of any target (paper: Go, 1 m, 30 s)."""

    targets: tuple[str, ...]
    """Keys of the entities that count ("object:2", "furniture:0", "door:0")."""
    radius_m: float = NEAR_M
    """How close the solver's centre must get to a target's footprint (a landmark's centre)."""

    name: ClassVar[str] = "go"

    def _judge(self, scene: SceneState) -> Verdict:
        x, y = scene.avatars["solver"].pos_m
        best = min(((distance_to(scene, x, y, k), k) for k in self.targets), default=None)
        if best is None:
            return pending("no target")
        d, key = best
        if d <= self.radius_m:
            return won(f"solver {d:.2f} m from {_describe(scene, key)}")
        return pending(f"solver {d:.2f} m from the nearest target")


@dataclass(frozen=True, kw_only=True)
class Lift(Task):
    """Lift an X: the solver holds an X higher than 1 m; holding anything else loses (paper: Lift, 2 min)."""

    targets: tuple[str, ...]
    """Keys of the objects that count as X ("object:3")."""
    height_m: float = LIFT_HEIGHT_M
    """The held X's centre (middle of its bounding box) must be above this."""

    name: ClassVar[str] = "lift"

    def _judge(self, scene: SceneState) -> Verdict:
        held = scene.avatars["solver"].held
        if held < 0:
            return pending("solver holds nothing")
        key = f"object:{held}"
        if key not in self.targets:
            return lost(f"solver lifted {_describe(scene, key)}, not an X")
        z = scene.objects[held].centre_m[2]
        if z > self.height_m:
            return won(f"{_describe(scene, key)} held at {z:.2f} m")
        return pending(f"{_describe(scene, key)} held at {z:.2f} m")


@dataclass(frozen=True, kw_only=True)
class Position(Task):
    """Put an X near a Y: some X within 1 m of some Y (paper: Position, 1 m, 2 min)."""

    movers: tuple[str, ...]
    """Keys of the objects that count as X."""
    references: tuple[str, ...]
    """Keys of the objects or furniture that count as Y."""
    radius_m: float = NEAR_M
    """How close an X's centre must get to a Y's footprint."""

    name: ClassVar[str] = "position"

    def _judge(self, scene: SceneState) -> Verdict:
        for x in self.movers:
            for y in self.references:
                if is_near(scene, x, y, self.radius_m):
                    return won(f"{_describe(scene, x)} within {self.radius_m:g} m of {_describe(scene, y)}")
        return pending("no X near a Y")


@dataclass(frozen=True, kw_only=True)
class Question(Task):
    """A question: the episode ends on the solver's first utterance after it, scored by its answer."""

    name: ClassVar[str] = "question"

    def accepts(self, answer: str | bool | int | None) -> bool:
        """Returns whether a parsed answer is correct."""
        raise NotImplementedError

    def _judge(self, scene: SceneState) -> Verdict:
        text = solver_answer(self, scene)
        if text is None:
            return pending("no answer yet")
        answer = parse_answer(self.instruction.kind, text)
        shown = text if len(text) <= 60 else text[:57] + "..."  # reasons stay one short line
        if self.accepts(answer):
            return won(f"answered {shown!r} ({answer!r})")
        return lost(f"answered {shown!r} ({answer!r}); expected {self.expected()}")

    def expected(self) -> str:
        """Returns the correct answers in words, for verdict reasons."""
        raise NotImplementedError


@dataclass(frozen=True, kw_only=True)
class Colour(Question):
    """What colour is the X: the answer names X's colour (paper: Colour, 2 min)."""

    answers: frozenset[str]
    """The allowed correct colours (one, for a well-posed question)."""

    name: ClassVar[str] = "colour"

    def accepts(self, answer) -> bool:
        """Returns whether the parsed answer is an allowed colour."""
        return isinstance(answer, str) and answer in self.answers

    def expected(self) -> str:
        """Returns the allowed colours."""
        return " or ".join(sorted(self.answers))


@dataclass(frozen=True, kw_only=True)
class Existence(Question):
    """Is there an X in the room: yes or no (paper: Exist, 2 min)."""

    answer: bool
    """True when an X exists."""

    name: ClassVar[str] = "existence"

    def accepts(self, answer) -> bool:
        """Returns whether the parsed answer is the right yes/no."""
        return isinstance(answer, bool) and answer == self.answer

    def expected(self) -> str:
        """Returns "yes" or "no"."""
        return "yes" if self.answer else "no"


@dataclass(frozen=True, kw_only=True)
class Count(Question):
    """How many X are there in the room: a number (paper: Count, answers 0-5, 2 min)."""

    answer: int
    """How many X there are."""

    name: ClassVar[str] = "count"

    def accepts(self, answer) -> bool:
        """Returns whether the parsed answer is the right number."""
        return isinstance(answer, int) and not isinstance(answer, bool) and answer == self.answer

    def expected(self) -> str:
        """Returns the number."""
        return str(self.answer)
