"""`instruction_check`: words or an `Instruction` become a judge, or a reason why not (one for every caller)."""

from __future__ import annotations

from test_tasks_helpers import furn, obj, scene

from sim.phrasing import parse
from sim.tasks import Go, Lift, instruction_check

ROOM = scene(objects=(obj(0, "rubber duck", "red"),), furniture=(furn(0, "bed"),))


def test_words_with_no_instruction_give_none_and_say_so():
    check = instruction_check(ROOM, "hello there", action_step=5, control_hz=30)
    assert (check.instruction, check.task, check.problem) == (None, None, "no instruction in 'hello there'")


def test_an_instruction_the_room_cannot_judge_keeps_the_instruction_and_the_builders_reason():
    check = instruction_check(ROOM, "lift the car", action_step=5, control_hz=30)
    assert check.instruction == parse("lift the car") and check.task is None
    assert check.problem.startswith("lift instruction: no object 'car' in this room")


def test_a_judgeable_line_is_judged_from_the_step_whose_action_carries_it():
    check = instruction_check(ROOM, "lift the duck", action_step=7, control_hz=15)
    assert isinstance(check.task, Lift) and check.problem == ""
    assert (check.task.delay_steps, check.task.instruction_step, check.task.control_hz) == (7, 8, 15)
    assert check.task.targets == ("object:0",)


def test_a_parsed_instruction_is_taken_as_it_is():
    instruction = parse("go to the bed")
    check = instruction_check(ROOM, instruction, action_step=0, control_hz=30)
    assert check.instruction is instruction and isinstance(check.task, Go)
