"""Tasks: judges of instructions and questions over `SceneState`s, and the paper's six probe setups.

`make_probe(kind, rng)` builds a probe room and its task; `task_for(room, instruction)` builds the judge
of any instruction; `task.check(scene)` returns a `Verdict` each step.
"""

from sim.room_scene import scene_of_room
from sim.tasks.answers import parse_answer
from sim.tasks.base import (
    GO_TIME_LIMIT_S,
    LIFT_HEIGHT_M,
    MAX_DELAY_S,
    TIME_LIMIT_S,
    Task,
    Verdict,
)
from sim.tasks.builder import task_for
from sim.tasks.games import Bring, PositionYourself, PutOn, PutUnder, Row, Touch
from sim.tasks.probe_setup import HELD_OUT_KINDS, PROBE_KINDS, make_probe
from sim.tasks.probes import Colour, Count, Existence, Go, Lift, Position, Question

__all__ = [
    "GO_TIME_LIMIT_S",
    "HELD_OUT_KINDS",
    "LIFT_HEIGHT_M",
    "MAX_DELAY_S",
    "PROBE_KINDS",
    "TIME_LIMIT_S",
    "Bring",
    "Colour",
    "Count",
    "Existence",
    "Go",
    "Lift",
    "Position",
    "PositionYourself",
    "PutOn",
    "PutUnder",
    "Question",
    "Row",
    "Task",
    "Touch",
    "Verdict",
    "make_probe",
    "parse_answer",
    "scene_of_room",
    "task_for",
]
