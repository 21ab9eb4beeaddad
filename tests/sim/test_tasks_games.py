"""The language games a program can judge: each rule on hand-built scenes, success and failure."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_tasks_helpers import avatar, furn, obj, scene

from sim.instructions import Instruction, Ref
from sim.tasks import Bring, PositionYourself, PutOn, PutUnder, Row, Touch, task_for
from sim.tasks.games import row_fit

DUCK, TEDDY = Ref("object", "rubber duck"), Ref("object", "teddy")
TABLE = Ref("furniture", "dining table")
STEP = 10  # after the instruction (delay 0: said at step 0, in the transcript at step 1)


def judge(task, *args, **kwargs):
    return task.check(scene(*args, step=STEP, **kwargs))


# ---------------------------------------------------------------------------------------------- bring
def test_bring_me_an_x_within_one_metre_of_the_setter():
    far = [obj(0, xy=(2.0, 6.0)), obj(1, "teddy", xy=(6.5, 1.5))]
    task = task_for(scene(far), Instruction("bring", target=DUCK))
    assert isinstance(task, Bring) and task.time_limit_s == 120.0
    assert judge(task, far).done is False  # the teddy by the setter is not the X
    near = [obj(0, xy=(6.2, 1.4)), far[1]]
    assert judge(task, near).success is True
    held = [obj(0, xy=(6.3, 1.0), z=1.0, held_by="solver"), far[1]]
    assert judge(task, held, solver=avatar("solver", (5.8, 1.0), held=0)).success is True
    assert task.check(scene(far, step=task.deadline_step)).success is False


# --------------------------------------------------------------------------------------------- put on
def on_table(held_by=None, dz=0.0, xy=(4.5, 0.7)):
    return obj(0, xy=xy, z=0.75 + dz, held_by=held_by)


def test_put_on_furniture_rests_on_its_surface_and_let_go():
    table = [furn(0)]
    task = task_for(scene([obj(0)], table), Instruction("put_on", target=DUCK, reference=TABLE))
    assert isinstance(task, PutOn)
    assert judge(task, [obj(0)], table).done is False
    assert judge(task, [on_table()], table).success is True
    assert judge(task, [on_table(held_by="solver")], table).done is False  # still in the hand
    assert judge(task, [on_table(dz=0.3)], table).done is False  # hovering above it
    assert judge(task, [on_table(xy=(5.6, 0.7))], table).done is False  # beside it


def test_put_on_an_object_and_in_a_container():
    box = furn(
        0,
        "storage box",
        "green",
        lo=(0.0, 5.7),
        hi=(0.6, 6.3),
        height=0.3,
        surfaces=(((0.05, 5.75, 0.55, 6.25), 0.02),),
    )
    base = obj(1, "book", xy=(3.0, 3.0), height=0.07)
    on_book = obj(0, xy=(3.02, 3.01), z=0.07)
    task = task_for(
        scene([obj(0, xy=(2, 2)), base]), Instruction("put_on", target=DUCK, reference=Ref("object", "book"))
    )
    assert judge(task, [obj(0, xy=(2, 2)), base]).done is False
    assert judge(task, [on_book, base]).success is True
    into = task_for(
        scene([obj(0)], [box]), Instruction("put_on", target=DUCK, reference=Ref("furniture", "storage box"))
    )
    assert judge(into, [obj(0, xy=(0.3, 6.0), z=0.02)], [box]).success is True


def test_put_under_furniture():
    bed = furn(
        0, "bed", lo=(3.0, 0.0), hi=(5.2, 1.3), height=0.92, surfaces=(((3.05, 0.05, 5.15, 1.25), 0.54),)
    )
    task = task_for(
        scene([obj(0)], [bed]), Instruction("put_under", target=DUCK, reference=Ref("furniture", "bed"))
    )
    assert isinstance(task, PutUnder)
    assert judge(task, [obj(0, xy=(4.0, 0.6), height=0.2)], [bed]).success is True
    assert judge(task, [obj(0, xy=(4.0, 0.6), z=0.54)], [bed]).done is False  # on it, not under
    assert judge(task, [obj(0, xy=(4.0, 2.0))], [bed]).done is False
    with pytest.raises(ValueError, match="must be a furniture"):
        task_for(scene([obj(0), obj(1, "teddy")]), Instruction("put_under", target=DUCK, reference=TEDDY))


# ---------------------------------------------------------------------------------------------- touch
def test_touch_needs_the_held_x_in_contact_with_the_y():
    things = [obj(0, xy=(4.4, 1.5), z=0.5, held_by="solver"), obj(1, "teddy", xy=(2, 2))]
    table = [furn(0)]
    task = task_for(scene(things, table), Instruction("touch", target=DUCK, reference=TABLE))
    assert isinstance(task, Touch)
    holding = avatar("solver", (4.4, 2.2), held=0)
    contact = frozenset({("furniture:0", "object:0")})
    assert judge(task, things, table, solver=holding, contacts=contact).success is True
    assert judge(task, things, table, solver=holding).done is False  # no contact
    dropped = [obj(0, xy=(4.4, 1.5)), things[1]]
    assert judge(task, dropped, table, contacts=contact).done is False  # touching, but not held
    wrong = avatar("solver", (4.4, 2.2), held=1)
    assert (
        judge(task, things, table, solver=wrong, contacts=frozenset({("furniture:0", "object:1")})).done
        is False
    )
    shelf = task_for(
        scene(things, table), Instruction("touch", target=DUCK, reference=Ref("landmark", "shelf"))
    )
    assert judge(shelf, things, table, solver=holding, contacts=frozenset({("object:0", "shelf:0")})).success
    with pytest.raises(ValueError, match="part of the wall"):
        task_for(scene(things, table), Instruction("touch", target=DUCK, reference=Ref("landmark", "door")))


# ------------------------------------------------------------------------------------------------ row
def three(xys, held=None):
    types = ["rubber duck", "teddy", "car"]
    return [obj(i, types[i], xy=xy, held_by="solver" if i == held else None) for i, xy in enumerate(xys)]


ROW = Instruction("row", members=(DUCK, TEDDY, Ref("object", "car")))


def test_row_of_three_named_objects():
    task = task_for(scene(three([(1, 1), (5, 5), (2, 6)])), ROW)
    assert isinstance(task, Row)
    line = [(2.0, 2.0), (2.5, 2.55), (3.0, 3.0)]  # diagonal, 0.04 m off
    assert judge(task, three(line)).success is True
    assert judge(task, three([(2.0, 2.0), (2.5, 2.4), (3.0, 2.0)])).done is False  # a 0.4 m kink
    assert judge(task, three([(2.0, 2.0), (2.1, 2.0), (2.2, 2.0)])).done is False  # a heap, 0.2 m long
    assert judge(task, three(line, held=1)).done is False  # one still in the hand


def test_row_picks_distinct_objects_per_member():
    ducks = [obj(0, xy=(2, 2)), obj(1, xy=(2.5, 2)), obj(2, "teddy", xy=(6, 6))]
    task = task_for(scene(ducks), Instruction("row", members=(DUCK, DUCK, TEDDY)))
    assert judge(task, ducks).done is False
    lined = ducks[:2] + [obj(2, "teddy", xy=(3.0, 2.05))]
    assert judge(task, lined).success is True
    with pytest.raises(ValueError, match="fewer distinct objects"):
        task_for(scene(ducks[:1] + ducks[2:]), Instruction("row", members=(DUCK, DUCK, TEDDY)))
    with pytest.raises(ValueError, match="need 3 or more"):
        task_for(scene(ducks), Instruction("row", members=(DUCK, TEDDY)))


def test_row_fit_measures_offset_and_spread():
    offset, spread = row_fit(np.array([[0.0, 0.0], [1.0, 0.1], [2.0, 0.0]]))
    assert offset == pytest.approx(1 / 15)  # the middle point, 0.1 m above the other two, to the mean line
    assert spread == pytest.approx(2.0, abs=0.01)


# ------------------------------------------------------------------------------------ position yourself
@pytest.mark.parametrize(
    "relation, bearing_deg, distance_m, ok",
    [
        ("near", 123.0, 0.8, True),
        ("near", 0.0, 1.3, False),
        ("in_front_of", 0.0, 1.5, True),
        ("in_front_of", 40.0, 1.5, True),
        ("in_front_of", 60.0, 1.5, False),
        ("in_front_of", 0.0, 2.5, False),
        ("behind", 180.0, 1.0, True),
        ("behind", 0.0, 1.0, False),
        ("left_of", 90.0, 1.0, True),
        ("left_of", -90.0, 1.0, False),
        ("right_of", -90.0, 1.0, True),
    ],
)
def test_position_yourself_in_the_setters_frame(relation, bearing_deg, distance_m, ok):
    setter_yaw = math.radians(30)  # the setter faces 30 degrees left of +x
    a = setter_yaw + math.radians(bearing_deg)
    solver = (4.0 + distance_m * math.cos(a), 4.0 + distance_m * math.sin(a))
    task = task_for(scene(), Instruction("position_yourself", relation=relation))
    assert isinstance(task, PositionYourself)
    verdict = judge(task, setter=avatar("setter", (4.0, 4.0), setter_yaw), solver=solver)
    assert (verdict.success is True) is ok


def test_position_yourself_near_a_reference_is_go():
    task = task_for(scene([], [furn(0)]), Instruction("position_yourself", relation="near", reference=TABLE))
    assert judge(task, [], [furn(0)], solver=(4.5, 2.0)).success is True
    with pytest.raises(ValueError, match="relation is missing"):
        task_for(scene(), Instruction("position_yourself"))


def test_every_kind_has_a_judge_and_garbled_rooms_get_clear_errors():
    room = scene(three([(1, 1), (5, 5), (2, 6)]), [furn(0)])
    for kind in ("go", "lift", "bring", "colour", "existence", "count"):
        assert task_for(room, Instruction(kind, target=DUCK)).instruction.kind == kind
    with pytest.raises(ValueError, match="target is missing"):
        task_for(room, Instruction("lift"))
    with pytest.raises(ValueError, match="RoomSpec or a SceneState"):
        task_for("a room", Instruction("lift", target=DUCK))
