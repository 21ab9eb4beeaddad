"""The six probe tasks: judges on hand-built scenes, answers, and well-posed, deterministic setups."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_tasks_helpers import avatar, furn, obj, scene

from sim import Playroom, SimConfig
from sim.instructions import Instruction, Ref
from sim.relations import NEAR_M, distance_to, is_near, matches
from sim.sampling import held_out_pairs_in, sample_room
from sim.tasks import (
    PROBE_KINDS,
    Colour,
    Count,
    Existence,
    Go,
    Lift,
    Position,
    make_probe,
    parse_answer,
    scene_of_room,
    task_for,
)
from sim.tasks.placement import add_object, recolour_object

DUCK = Ref("object", "rubber duck")
DELAY = 30  # the instruction is said when step_count == 30, so it sits at transcript step 31
AFTER = DELAY + 5  # a step well after the instruction


def question(kind, **answer):
    cls = {"colour": Colour, "existence": Existence, "count": Count}[kind]
    return cls(instruction=Instruction(kind, target=DUCK), time_limit_s=120.0, delay_steps=DELAY, **answer)


def said(text, step=AFTER, role="solver"):
    return scene(step=step + 1, transcript=((DELAY + 1, "setter", "..."), (step, role, text)))


# ------------------------------------------------------------------------------------------------ timing
def test_nothing_counts_before_the_instruction_and_the_time_limit_runs_from_it():
    task = Go(
        instruction=Instruction("go", target=DUCK),
        time_limit_s=30.0,
        delay_steps=DELAY,
        targets=("object:0",),
    )
    near = [obj(0, xy=(1.5, 1.0))]
    assert task.instruction_step == DELAY + 1 and task.deadline_step == DELAY + 1 + 30 * 30
    assert task.check(scene(near, step=DELAY)).done is False  # already near, but not yet asked
    assert task.check(scene(near, step=DELAY + 1)).success is True
    far = [obj(0, xy=(6.0, 6.0))]
    assert task.check(scene(far, step=task.deadline_step - 1)).done is False
    late = task.check(scene(far, step=task.deadline_step))
    assert late.done and late.success is False and "time limit" in late.reason


@pytest.mark.parametrize("bad", [{"delay_steps": -1}, {"delay_steps": 1.5}, {"time_limit_s": 0.0}])
def test_bad_timing_is_rejected(bad):
    fields = {"instruction": Instruction("go", target=DUCK), "time_limit_s": 30.0, "targets": ("object:0",)}
    with pytest.raises(ValueError, match=next(iter(bad))):
        Go(**(fields | bad))


# -------------------------------------------------------------------------------------------------- go
@pytest.mark.parametrize(
    "target, key",
    [
        (Ref("object", "rubber duck"), "object:0"),
        (Ref("furniture", "dining table"), "furniture:0"),
        (Ref("landmark", "door"), "door:0"),
        (Ref("landmark", "shelf"), "shelf:0"),
    ],
)
def test_go_within_one_metre_of_an_object_furniture_or_landmark(target, key):
    things = {"objects": [obj(0, xy=(6.0, 6.0))], "furniture": [furn(0)]}
    start = scene(**things, solver=(3.0, 4.0), step=5)
    task = task_for(start, Instruction("go", target=target))
    assert task.targets == (key,) and task.time_limit_s == 30.0
    assert task.check(start).done is False
    goal = {"object:0": (6.0, 5.2), "furniture:0": (4.5, 2.3), "door:0": (0.9, 4.0), "shelf:0": (4.0, 1.1)}[
        key
    ]
    assert task.check(scene(**things, solver=goal, step=5)).success is True
    assert task.check(scene(**things, solver=(3.0, 4.0), step=task.deadline_step)).success is False


# ------------------------------------------------------------------------------------------------ lift
def lift_scene(held, z=1.0, step=AFTER):
    ducks = [obj(0, colour="orange", xy=(2, 2)), obj(1, colour="blue", xy=(5, 5)), obj(2, "teddy", xy=(6, 2))]
    if held >= 0:
        o = ducks[held]
        ducks[held] = obj(held, o.type, o.colour, xy=(1.5, 1.0), z=z, held_by="solver")
    return scene(ducks, solver=avatar("solver", (1.0, 1.0), held=held), step=step)


def test_lift_an_x_above_one_metre_wins_lifting_a_non_x_loses():
    task = task_for(lift_scene(-1), Instruction("lift", target=DUCK), delay_steps=DELAY)
    assert task.targets == ("object:0", "object:1")
    assert task.check(lift_scene(-1)).done is False
    assert task.check(lift_scene(0, z=0.5)).done is False  # held, centre at 0.6 m
    assert task.check(lift_scene(0, z=0.95)).success is True  # centre at 1.05 m
    wrong = task.check(lift_scene(2, z=1.2))
    assert wrong.done and wrong.success is False and "teddy" in wrong.reason
    assert task.check(lift_scene(-1, step=task.deadline_step)).success is False


def test_held_out_lift_counts_the_distractor_as_a_non_x():
    task = task_for(lift_scene(-1), Instruction("lift", target=Ref("object", "rubber duck", "orange")))
    assert task.targets == ("object:0",)
    assert task.check(lift_scene(1, z=1.2)).success is False  # the blue duck
    assert task.check(lift_scene(0, z=1.2)).success is True


# -------------------------------------------------------------------------------------------- position
def test_position_x_within_one_metre_of_a_y():
    def room(duck_xy):
        return scene([obj(0, xy=duck_xy), obj(1, "teddy", xy=(6.0, 6.0))], [furn(0)], step=5)

    task = task_for(room((2.0, 5.0)), Instruction("position", target=DUCK, reference=Ref("furniture")))
    assert task.check(room((2.0, 5.0))).done is False
    assert task.check(room((4.5, 2.3))).success is True  # 0.9 m from the table's edge
    to_teddy = task_for(
        room((2.0, 5.0)), Instruction("position", target=DUCK, reference=Ref("object", "teddy"))
    )
    assert to_teddy.check(room((4.5, 2.3))).done is False  # near the table, not the teddy
    assert to_teddy.check(room((5.5, 5.5))).success is True


# ------------------------------------------------------------------------------------------- questions
@pytest.mark.parametrize(
    "text, ok",
    [
        ("yellow", True),
        ("Yellow!", True),
        ("it is yellow", True),
        ("yelow", True),
        ("YELLOW.", True),
        ("red", False),
        ("yellow? no, red", True),
        ("i dont know", False),
        ("", False),
    ],
)
def test_colour_answers(text, ok):
    task = question("colour", answers=frozenset({"yellow"}))
    verdict = task.check(said(text))
    assert verdict.done and verdict.success is ok


@pytest.mark.parametrize(
    "text, answer", [("yes", True), ("Yes, there is!", True), ("yeah", True), ("nope", False), ("no", False)]
)
def test_existence_answers(text, answer):
    assert question("existence", answer=answer).check(said(text)).success is True
    assert question("existence", answer=not answer).check(said(text)).success is False


@pytest.mark.parametrize(
    "text, n",
    [
        ("3", 3),
        ("three", 3),
        ("there are tow ducks", 2),
        ("foue", 4),
        ("none", 0),
        ("zero", 0),
        ("5", 5),
        ("two", 2),
    ],
)
def test_count_answers(text, n):
    assert question("count", answer=n).check(said(text)).success is True
    assert question("count", answer=(n + 1) % 6).check(said(text)).success is False


def test_question_ends_on_the_first_utterance_after_the_instruction_only():
    task = question("colour", answers=frozenset({"red"}))
    before = scene(step=AFTER, transcript=((10, "solver", "blue"), (DELAY + 1, "setter", "what colour")))
    assert task.check(before).done is False
    same_step = scene(
        step=AFTER, transcript=((DELAY + 1, "setter", "what colour"), (DELAY + 1, "solver", "blue"))
    )
    assert task.check(same_step).done is False  # said before it could have heard the question
    setter_only = scene(step=AFTER, transcript=((DELAY + 1, "setter", "red"),))
    assert task.check(setter_only).done is False
    first = scene(step=AFTER, transcript=((DELAY + 3, "solver", "blue"), (DELAY + 4, "solver", "red")))
    assert task.check(first).success is False
    assert task.check(scene(step=task.deadline_step)).success is False  # no answer in 2 min


GARBLED = ["", " ", "🦆🦆🦆", "x" * 10_000, "yellow " * 2_000, "\x00\n\t", "ΑΒΓ 三", "1" * 5000, "-3", "½"]


@pytest.mark.parametrize("text", GARBLED)
@pytest.mark.parametrize("kind", ["colour", "existence", "count"])
def test_garbled_answers_never_raise(kind, text):
    parse_answer(kind, text)
    answer = {
        "colour": {"answers": frozenset({"red"})},
        "existence": {"answer": True},
        "count": {"answer": 2},
    }
    verdict = question(kind, **answer[kind]).check(said(text))
    assert verdict.done and isinstance(verdict.reason, str) and len(verdict.reason) < 300


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=300), st.sampled_from(["colour", "existence", "count"]))
def test_parse_answer_never_raises(text, kind):
    assert parse_answer(kind, text) is None or isinstance(parse_answer(kind, text), str | bool | int)


def test_common_words_are_not_read_as_typos():
    assert parse_answer("count", "there are two") == 2
    assert parse_answer("count", "for sure two") == 2
    assert parse_answer("colour", "i read it as blue") == "blue"


# ------------------------------------------------------------------------------------------- task_for
def test_impossible_requests_say_what_is_missing():
    room = scene([obj(0, "teddy")], [furn(0)])
    with pytest.raises(ValueError, match="no object 'rubber duck'.*red teddy"):
        task_for(room, Instruction("lift", target=DUCK))
    with pytest.raises(ValueError, match="must be a object"):
        task_for(room, Instruction("lift", target=Ref("furniture", "dining table")))
    with pytest.raises(ValueError, match="reference is missing"):
        task_for(room, Instruction("position", target=Ref("object", "teddy")))
    with pytest.raises(ValueError, match="no landmark 'window'"):
        task_for(room, Instruction("go", target=Ref("landmark", "window")))
    assert task_for(room, Instruction("existence", target=DUCK)).answer is False
    assert task_for(room, Instruction("count", target=DUCK)).answer == 0


# ---------------------------------------------------------------------------------------------- setups
SEEDS = range(50)


def probes(kind, seeds=SEEDS, held_out=None):
    return [make_probe(kind, np.random.default_rng(s), held_out=held_out) for s in seeds]


def assert_common(room, task, kind):
    assert task.instruction.kind == kind and task.instruction.text == ""
    assert 0 <= task.delay_steps <= 300  # up to 10 s at 30 Hz
    assert task.time_limit_s == (30.0 if kind == "go" else 120.0)
    assert task.check(scene_of_room(room)).done is False  # nothing is decided at reset


def test_go_setups_name_a_target_the_solver_is_not_already_near():
    categories = set()
    for room, task in probes("go"):
        assert_common(room, task, "go")
        s = scene_of_room(room)
        x, y = room.avatars["solver"].pos_m
        assert task.targets == matches(task.instruction.target, s)
        assert all(distance_to(s, x, y, k) > NEAR_M for k in task.targets)
        categories.add(task.instruction.target.category)
    assert categories == {"object", "furniture", "landmark"}


def test_lift_setups_have_an_x():
    for room, task in probes("lift"):
        assert_common(room, task, "lift")
        assert isinstance(task, Lift)
        assert task.targets and all(k.startswith("object:") for k in task.targets)


def test_position_setups_start_with_no_x_near_a_y():
    kinds = set()
    for room, task in probes("position"):
        assert_common(room, task, "position")
        assert isinstance(task, Position)
        s = scene_of_room(room)
        assert task.movers and task.references and not set(task.movers) & set(task.references)
        assert not any(is_near(s, x, y) for x in task.movers for y in task.references)
        kinds.add(task.instruction.reference.category)
    assert kinds == {"object", "furniture"}


def test_colour_setups_have_exactly_one_x():
    for room, task in probes("colour"):
        assert_common(room, task, "colour")
        (key,) = matches(task.instruction.target, scene_of_room(room))
        assert len(task.answers) == 1


def test_existence_is_balanced_over_200_seeds():
    answers = []
    for room, task in probes("existence", range(200)):
        assert_common(room, task, "existence")
        assert task.answer == bool(matches(task.instruction.target, scene_of_room(room)))
        answers.append(task.answer)
    assert 80 <= sum(answers) <= 120


def test_count_answers_cover_zero_to_five_and_match_the_room():
    seen = set()
    for room, task in probes("count", range(100)):
        assert_common(room, task, "count")
        assert task.answer == len(matches(task.instruction.target, scene_of_room(room)))
        seen.add(task.answer)
    assert seen == set(range(6))


HELD_OUT = ("orange", "rubber duck")


@pytest.mark.parametrize("kind", ["lift", "go", "position"])
def test_held_out_instructions_name_the_combination_and_have_a_distractor(kind):
    for room, task in probes(kind, range(20), HELD_OUT):
        target = task.instruction.target
        assert (target.colour, target.type) == HELD_OUT
        ducks = [o.colour for o in room.objects if o.type == "rubber duck"]
        assert "orange" in ducks and any(c != "orange" for c in ducks)
        assert held_out_pairs_in(room) == (HELD_OUT,)  # the sampler's exclusion is lifted for it only


def test_held_out_colour_has_a_single_orange_duck():
    for room, task in probes("colour", range(20), HELD_OUT):
        assert [o.colour for o in room.objects if o.type == "rubber duck"] == ["orange"]
        assert task.answers == frozenset({"orange"}) and task.instruction.target.colour is None


def test_ordinary_probes_never_hold_an_orange_duck():
    # Count adds objects in random colours; 600 seeds give it ~30 ducks to colour.
    for kind in PROBE_KINDS:
        for room, _ in probes(kind, range(600) if kind == "count" else SEEDS):
            assert held_out_pairs_in(room) == (), kind


def test_placement_refuses_a_held_out_pair_unless_the_caller_lifts_it():
    room, rng = sample_room(0), np.random.default_rng(0)
    with pytest.raises(ValueError, match="add_object colour: 'orange' rubber duck is held out"):
        add_object(room, rng, "rubber duck", "orange")
    with_red = add_object(room, rng, "rubber duck", "red")
    duck = len(with_red.objects) - 1
    with pytest.raises(ValueError, match="recolour_object colour: 'orange' rubber duck is held out"):
        recolour_object(with_red, duck, "orange")
    assert held_out_pairs_in(recolour_object(with_red, duck, "orange", exclude=())) == (HELD_OUT,)
    with_orange = add_object(room, rng, "rubber duck", "orange", exclude=())
    assert held_out_pairs_in(with_orange) == (HELD_OUT,)
    assert held_out_pairs_in(with_orange, ()) == ()


@pytest.mark.parametrize("kind", PROBE_KINDS)
def test_setups_are_deterministic(kind):
    held_out = HELD_OUT if kind in ("lift", "colour") else None
    a = make_probe(kind, np.random.default_rng(11), held_out=held_out)
    assert a == make_probe(kind, np.random.default_rng(11), held_out=held_out)
    assert a != make_probe(kind, np.random.default_rng(12), held_out=held_out)


@pytest.mark.parametrize(
    "kind, held_out, match",
    [("jump", None, "kind"), ("count", HELD_OUT, "no held-out"), ("lift", ("orange", "duck"), "held_out")],
)
def test_bad_probe_requests_are_rejected(kind, held_out, match):
    with pytest.raises(ValueError, match=match):
        make_probe(kind, np.random.default_rng(0), held_out=held_out)


def test_probe_rooms_compile_and_nothing_interpenetrates():
    world = Playroom(SimConfig(rendered_roles=()))
    cases = [(k, None) for k in PROBE_KINDS] + [(k, HELD_OUT) for k in ("lift", "go", "position", "colour")]
    for kind, held_out in cases:
        for seed in range(3):
            room, task = make_probe(kind, np.random.default_rng(seed), held_out=held_out)
            world.reset(room)
            deep = [c.dist for c in world.data.contact[: world.data.ncon] if c.dist < -1e-3]
            assert deep == [], (kind, seed)
            live = world.scene()
            assert task.check(live).done is False
            for a, b in zip(live.objects, scene_of_room(room).objects, strict=True):
                assert math.dist(a.centre_m, b.centre_m) < 0.01, (kind, seed, a.type)
    world.close()


def test_added_and_moved_objects_keep_clear_of_everything_over_50_seeds():
    from sim.tasks.placement import furniture_rect, radius_of

    cases = [("count", None), ("position", None), ("colour", HELD_OUT), ("lift", HELD_OUT), ("go", HELD_OUT)]
    for kind, held_out in cases:
        for room, _ in probes(kind, held_out=held_out):
            rects = [furniture_rect(room, i) for i in range(len(room.furniture))]
            discs = [(*a.pos_m, 0.25) for a in room.avatars.values()]
            raised: dict[str, list] = {}
            for o in room.objects:
                x, y, r = o.pos_m[0], o.pos_m[1], radius_of(o.type, o.size)
                others = discs if o.support == "floor" else raised.setdefault(o.support, [])
                assert all(math.hypot(x - ox, y - oy) >= r + orad for ox, oy, orad in others), (kind, o)
                if o.support == "floor":
                    assert room.contains(x, y, margin=r)
                    assert not any(
                        r0.x0 < x + r and x - r < r0.x1 and r0.y0 < y + r and y - r < r0.y1 for r0 in rects
                    )
                others.append((x, y, r))
