"""The five games judged beside the first twelve: push object, arrange, say what you see, describe location,
do two things in a row. Each rule on hand-built scenes: success, failure and edge cases."""

from __future__ import annotations

import dataclasses

import pytest
from test_tasks_helpers import avatar, furn, obj, scene

from sim.description_words import named_things, stated_relations
from sim.instructions import Instruction, Ref
from sim.scene import SceneAvatar
from sim.tasks import Arrange, DescribeLocation, Push, SayWhatYouSee, TwoInARow, task_for
from sim.tasks.arrangements import shape_fit

DUCK, BALL, CAR, TEDDY = (Ref("object", t) for t in ("rubber duck", "football", "car", "teddy"))
STEP = 10  # after the instruction (delay 0: said at step 0, in the transcript at step 1)


def judge(task, *args, **kwargs):
    return task.check(scene(*args, step=kwargs.pop("step", STEP), **kwargs))


def holding(index: int, xy=(1.0, 1.0)) -> SceneAvatar:
    return avatar("solver", xy, held=index)


# ---------------------------------------------------------------------------------------------- push
def test_push_moves_x_with_a_held_object_touching_it():
    start = [obj(0, xy=(3.0, 3.0)), obj(1, "football", xy=(2.0, 2.0))]
    task = task_for(scene(start), Instruction("push", target=DUCK))
    assert isinstance(task, Push) and task.time_limit_s == 120.0 and task.starts_m == ((3.0, 3.0),)
    pushed = [obj(0, xy=(3.4, 3.0)), obj(1, "football", xy=(3.2, 3.0), z=0.05, held_by="solver")]
    contact = frozenset({("object:0", "object:1")})
    assert judge(task, pushed, solver=holding(1), contacts=contact).success is True
    assert judge(task, pushed, solver=holding(1)).done is False  # moved, but nothing holds it to it now
    short = [obj(0, xy=(3.2, 3.0)), pushed[1]]
    assert judge(task, short, solver=holding(1), contacts=contact).done is False  # 0.2 m < 0.3 m


def test_push_lost_when_the_x_is_picked_up_and_body_pushes_do_not_count():
    start = [obj(0, xy=(3.0, 3.0)), obj(1, "football", xy=(2.0, 2.0))]
    task = task_for(scene(start), Instruction("push", target=DUCK))
    carried = [obj(0, xy=(3.5, 3.0), z=1.0, held_by="solver"), start[1]]
    verdict = judge(task, carried, solver=holding(0))
    assert verdict.success is False and "pushed, not carried" in verdict.reason
    kicked = [obj(0, xy=(3.6, 3.0)), start[1]]
    assert judge(task, kicked, contacts=frozenset({("object:0", "solver")})).done is False


def test_push_with_a_named_y_needs_that_y():
    room = [obj(0, xy=(3.0, 3.0)), obj(1, "football", xy=(2.0, 2.0)), obj(2, "car", xy=(5.0, 5.0))]
    task = task_for(scene(room), Instruction("push", target=DUCK, reference=CAR))
    moved = [obj(0, xy=(3.5, 3.0)), room[1], room[2]]
    assert judge(task, moved, solver=holding(1), contacts=frozenset({("object:0", "object:1")})).done is False
    assert judge(task, moved, solver=holding(2), contacts=frozenset({("object:0", "object:2")})).success
    with pytest.raises(ValueError, match="another object"):
        task_for(scene(room), Instruction("push", target=DUCK, reference=DUCK))


# ------------------------------------------------------------------------------------------- arrange
def _group(points, held=None):
    types = ("rubber duck", "football", "car", "teddy", "book")
    return [obj(i, types[i], xy=p, held_by="solver" if i == held else None) for i, p in enumerate(points)]


@pytest.mark.parametrize(
    ("arrangement", "good", "bad"),
    [
        ("line", [(2.0, 2.0), (2.6, 2.05), (3.2, 2.0)], [(2.0, 2.0), (2.6, 2.5), (3.2, 2.0)]),
        ("cluster", [(2.0, 2.0), (2.4, 2.0), (2.2, 2.3)], [(2.0, 2.0), (3.2, 2.0), (2.2, 2.3)]),
        (
            "circle",
            [(3.0, 2.4), (3.6, 3.0), (3.0, 3.6), (2.4, 3.0)],
            [(3.0, 2.4), (3.6, 3.0), (3.4, 2.5), (2.9, 2.4)],  # all along one side: an arc
        ),
        ("side_by_side", [(2.0, 2.0), (2.35, 2.0)], [(2.0, 2.0), (2.8, 2.0)]),
    ],
)
def test_arrangements_and_their_tolerances(arrangement, good, bad):
    members = tuple(Ref("object", o.type) for o in _group(good))
    task = task_for(scene(_group(bad)), Instruction("arrange", members=members, arrangement=arrangement))
    assert isinstance(task, Arrange)
    assert judge(task, _group(bad)).done is False
    assert judge(task, _group(good)).success is True
    assert judge(task, _group(good, held=0)).done is False  # a member still in the hand


def test_circle_needs_a_radius_and_side_by_side_the_same_height():
    heap = _group([(3.0, 3.0), (3.1, 3.0), (3.0, 3.1), (3.1, 3.1)])
    assert shape_fit("circle", heap)[0] is False  # 0.07 m from the middle: a heap, not a circle
    stacked = [obj(0, xy=(2.0, 2.0)), obj(1, "football", xy=(2.3, 2.0), z=0.3)]
    assert shape_fit("side_by_side", stacked)[0] is False


def test_arrange_refuses_a_wrong_count_or_shape_by_name():
    room = scene(_group([(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]))
    with pytest.raises(ValueError, match="side_by_side"):
        task_for(room, Instruction("arrange", members=(DUCK, BALL, CAR), arrangement="side_by_side"))
    with pytest.raises(ValueError, match="allowed"):
        Instruction("arrange", members=(DUCK, BALL), arrangement="square")


# ---------------------------------------------------------------------------------- say what you see
def _said(text, step=5):
    return ((0, "setter", "what do you see"), (step, "solver", text))


def test_say_what_you_see_names_something_in_view_and_nothing_absent():
    room = [obj(0, colour="red"), obj(1, "football", colour="blue")]
    table = [furn(0)]
    task = task_for(scene(room, table), Instruction("say_what_you_see"))
    assert isinstance(task, SayWhatYouSee) and task.time_limit_s == 120.0
    sees_duck = SceneAvatar("solver", (1.0, 1.0), 0.0, 0.0, (1.0, 1.0, 1.2), -1, (0,), ())
    sees_table = SceneAvatar("solver", (1.0, 1.0), 0.0, 0.0, (1.0, 1.0, 1.2), -1, (), (0,))

    def verdict(text, solver=sees_duck):
        return judge(task, room, table, solver=solver, transcript=_said(text))

    assert verdict("i see a red duck").success is True
    assert verdict("a table and a ball", sees_table).success is True
    assert verdict("i see a ball").success is False  # in the room, not in view
    assert verdict("i see a duck and a rocket").success is False  # no rocket here
    assert verdict("a blue duck").success is False  # the duck is red
    assert verdict("nothing much").success is False
    assert judge(task, room, table, solver=sees_duck).done is False  # no answer yet


# --------------------------------------------------------------------------------- describe location
def test_describe_location_states_a_true_relation():
    on_table = [obj(0, xy=(4.5, 0.7), z=0.75), obj(1, "football", xy=(2.0, 5.0))]
    table = [furn(0)]
    task = task_for(scene(on_table, table), Instruction("describe_location", target=DUCK))
    assert isinstance(task, DescribeLocation)

    def verdict(text, objects=on_table):
        return judge(task, objects, table, transcript=_said(text))

    assert verdict("it is on the table").success is True
    assert verdict("on top of the blue table").success is True
    assert verdict("it is near the table").success is True  # within 1 m of its footprint
    assert verdict("it is under the table").success is False
    assert verdict("on the red table").success is False  # the table is blue
    assert verdict("next to the ball").success is False  # 4.9 m away
    assert verdict("on the table next to the ball").success is False  # one true, one false
    assert verdict("it is over there").success is False  # no relation stated
    assert verdict("near the wall shelf").success is True  # the shelf at (4.0, 0.15): 0.6 m
    near_door = [obj(0, xy=(0.5, 4.0)), on_table[1]]
    assert verdict("its by the door", near_door).success is True


def test_stated_relations_and_named_things_read_synonyms_and_typos():
    assert stated_relations("its beside teh red armchair") == (
        ("near", named_things("armchair")[0].__class__("furniture", "arm chair", "red")),
    )
    assert [n.type for n in named_things("i see a soccer ball and a closet")] == ["football", "wardrobe"]
    assert named_things("a thing and a toy") == ()


# -------------------------------------------------------------------------------- two things in a row
def _pair(first, second, objects, furniture=()):
    return task_for(scene(objects, furniture), Instruction("two_in_a_row", steps=(first, second)))


def test_two_in_a_row_needs_the_second_after_the_first():
    room = [obj(0, xy=(3.0, 3.0)), obj(1, "football", xy=(6.0, 6.0))]
    go_duck, go_ball = Instruction("go", target=DUCK), Instruction("go", target=BALL)
    task = _pair(go_duck, go_ball, room)
    assert isinstance(task, TwoInARow) and task.time_limit_s == 120.0
    assert task.check(scene(room, step=5, solver=(6.0, 5.5))).done is False  # second first: not yet
    assert task.check(scene(room, step=6, solver=(3.0, 2.5))).done is False  # first done
    # The same step does not finish the second part; a later one does.
    assert task.check(scene(room, step=6, solver=(6.0, 5.5))).done is False
    assert task.check(scene(room, step=7, solver=(6.0, 5.5))).success is True


def test_two_in_a_row_is_lost_by_either_parts_own_rule_and_time_limit():
    room = [obj(0, xy=(3.0, 3.0)), obj(1, "football", xy=(6.0, 6.0))]
    lift_duck = Instruction("lift", target=DUCK)
    task = _pair(lift_duck, Instruction("go", target=BALL), room)
    wrong = [room[0], obj(1, "football", xy=(1.2, 1.0), z=1.0, held_by="solver")]
    verdict = task.check(scene(wrong, step=STEP, solver=holding(1)))
    assert verdict.success is False and verdict.reason.startswith("first part")
    # Go's own 30 s count from the step the first part was done.
    task = _pair(Instruction("go", target=DUCK), Instruction("go", target=BALL), room)
    assert task.check(scene(room, step=20, solver=(3.0, 2.5))).done is False
    late = task.check(scene(room, step=20 + 30 * 30 + 1, solver=(1.0, 1.0)))
    assert late.success is False and late.reason.startswith("second part")


def test_two_in_a_row_advance_is_the_pure_rule():
    room = [obj(0, xy=(3.0, 3.0)), obj(1, "football", xy=(6.0, 6.0))]
    task = _pair(Instruction("go", target=DUCK), Instruction("go", target=BALL), room)
    done, verdict = task.advance(None, scene(room, step=6, solver=(3.0, 2.5)))
    assert done == 6 and verdict.done is False
    assert task.advance(done, scene(room, step=9, solver=(6.0, 5.5)))[1].success is True
    task.check(scene(room, step=6, solver=(3.0, 2.5)))
    assert task.progress.first_done_step == 6
    assert dataclasses.replace(task).progress.first_done_step is None  # a copy starts afresh


def test_freestyle_has_no_program_judge_and_pairs_take_single_games():
    with pytest.raises(ValueError, match="people"):
        task_for(scene([obj(0)]), Instruction("freestyle", target=DUCK))
    with pytest.raises(ValueError, match="steps"):
        Instruction("two_in_a_row", steps=(Instruction("go", target=DUCK),))
    with pytest.raises(ValueError, match="steps"):
        Instruction("go", target=DUCK, steps=(Instruction("go", target=DUCK), Instruction("go", target=BALL)))
