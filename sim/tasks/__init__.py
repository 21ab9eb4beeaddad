"""Tasks: judges of instructions and questions over `SceneState`s, and the paper's six probe setups.

Every language game but freestyle has a judge here (freestyle is rated by people).

`make_probe(kind, rng)` builds a probe room and its task; `task_for(room, instruction)` builds the judge
of any instruction, and `instruction_check(scene, said, ...)` the judge of what a setter said, or why there
is none; `task.check(scene)` returns a `Verdict` each step.
"""

from sim.room_scene import scene_of_room
from sim.tasks.answers import parse_answer
from sim.tasks.arrangements import Arrange
from sim.tasks.base import (
    GO_TIME_LIMIT_S,
    LIFT_HEIGHT_M,
    MAX_DELAY_S,
    TIME_LIMIT_S,
    Task,
    Verdict,
)
from sim.tasks.builder import task_for
from sim.tasks.descriptions import DescribeLocation, SayWhatYouSee
from sim.tasks.games import Bring, PositionYourself, Push, PutOn, PutUnder, Row, Touch
from sim.tasks.instruction_check import InstructionCheck, instruction_check
from sim.tasks.probe_setup import HELD_OUT_KINDS, PROBE_KINDS, make_probe
from sim.tasks.probes import Colour, Count, Existence, Go, Lift, Position, Question
from sim.tasks.sequence import TwoInARow

__all__ = [
    "GO_TIME_LIMIT_S",
    "HELD_OUT_KINDS",
    "LIFT_HEIGHT_M",
    "MAX_DELAY_S",
    "PROBE_KINDS",
    "TIME_LIMIT_S",
    "Arrange",
    "Bring",
    "Colour",
    "Count",
    "DescribeLocation",
    "Existence",
    "Go",
    "InstructionCheck",
    "Lift",
    "Position",
    "PositionYourself",
    "Push",
    "PutOn",
    "PutUnder",
    "Question",
    "Row",
    "SayWhatYouSee",
    "Task",
    "Touch",
    "TwoInARow",
    "Verdict",
    "instruction_check",
    "make_probe",
    "parse_answer",
    "scene_of_room",
    "task_for",
]
