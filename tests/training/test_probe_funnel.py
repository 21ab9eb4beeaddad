"""The probe failure funnel (`training.probe_funnel`) on hand-built scene sequences, one per stage."""

from __future__ import annotations

import math

import pytest

from sim.instructions import Instruction, Ref
from sim.scene import Landmark, SceneAvatar, SceneFurniture, SceneObject, SceneState
from sim.tasks import Colour, Existence, Go, Lift, Position
from sim.world import AvatarObservation, AvatarPose
from training.probe_funnel import (
    APPROACH_M,
    STAGES,
    ProbeFunnel,
    aim_summary,
    funnel_counts,
    funnel_table,
    view_miss,
)

DELAY = 10  # the instruction is said at step_count 10 and sits at transcript step 11
ASKED = DELAY + 1
DUCK = Ref("object", "rubber duck")


def _obj(i, xy, type_="rubber duck", colour="red", z=0.0):
    x, y = xy
    return SceneObject(
        i,
        type_,
        colour,
        "medium",
        (x, y, z),
        (x, y, z + 0.1),
        (x - 0.1, y - 0.1, z),
        (x + 0.1, y + 0.1, z + 0.2),
    )


OBJECTS = (_obj(0, (6.0, 6.0)), _obj(1, (2.0, 6.0), type_="mug", colour="blue"))
BED = SceneFurniture(0, "bed", "green", "medium", (6.5, 1.0), 0.0, (6.0, 0.5, 0.0), (7.0, 1.5, 0.5))
DOOR = Landmark("door", 0, (0.0, 4.0, 1.05), 5)


def _scene(
    step, solver=(1.0, 1.0), held=-1, visible=(), furniture=(), objects=OBJECTS, said=(), yaw=0.0, pitch=0.0
):
    me = SceneAvatar("solver", solver, yaw, pitch, (*solver, 1.2), held, tuple(visible), tuple(furniture))
    setter = SceneAvatar("setter", (7.0, 7.0), 0.0, 0.0, (7.0, 7.0, 1.2))
    transcript = ((ASKED, "setter", "..."), *((s, "solver", t) for s, t in said))
    return SceneState(
        step,
        step / 30,
        (8.0, 8.0),
        (2.0, 2.0),
        objects,
        (BED,),
        (DOOR,),
        {"solver": me, "setter": setter},
        transcript=transcript,
    )


def _aiming(target=-1):
    pose = AvatarPose((1.0, 1.0), 0.0, 0.0, (1.0, 1.0, 1.2))
    return AvatarObservation(None, "", pose, -1, target, (), ())


def _play(task, frames):
    """Feeds (scene, grasp target) frames to a funnel as a run does and returns (stage, funnel)."""
    funnel = ProbeFunnel(task)
    verdict = None
    for scene, target in frames:
        funnel.update(scene, _aiming(target))
        verdict = task.check(scene)
        if verdict.done:
            break
    return funnel.stage(bool(verdict.success)), funnel


def _lift():
    return Lift(
        instruction=Instruction("lift", target=DUCK),
        time_limit_s=1.0,
        delay_steps=DELAY,
        targets=("object:0",),
    )


def _position():
    return Position(
        instruction=Instruction("position", target=DUCK, reference=Ref("furniture", "bed")),
        time_limit_s=1.0,
        delay_steps=DELAY,
        movers=("object:0",),
        references=("furniture:0",),
    )


NEAR_DUCK = (6.0, 5.9 - APPROACH_M + 0.1)  # 1.4 m from the duck's footprint (y 5.9 to 6.1)


@pytest.mark.parametrize("make_task", [_lift, _position])
@pytest.mark.parametrize(
    "frames, stage",
    [
        # The duck in view only before the instruction: not seen, as far as the funnel goes.
        ([(_scene(5, visible=(0,)), -1), (_scene(ASKED), -1), (_scene(40), -1)], "never_saw"),
        ([(_scene(ASKED, visible=(1,)), -1), (_scene(40, visible=(0,)), -1)], "not_approached"),
        # Seen, then 1.6 m away: not within APPROACH_M.
        (
            [(_scene(ASKED, visible=(0,)), -1), (_scene(40, solver=(6.0, 5.9 - APPROACH_M - 0.1)), -1)],
            "not_approached",
        ),
        ([(_scene(ASKED, visible=(0,)), -1), (_scene(40, solver=NEAR_DUCK), 1)], "not_aimed"),
        ([(_scene(ASKED, visible=(0,)), -1), (_scene(40, solver=NEAR_DUCK), 0)], "not_grabbed"),
        # A grab of the mug, never having seen the duck: the grab is what went wrong.
        ([(_scene(ASKED), -1), (_scene(40, held=1), -1)], "grabbed_wrong"),
    ],
)
def test_motor_stages_on_hand_built_sequences(make_task, frames, stage):
    assert _play(make_task(), frames)[0] == stage


def test_lift_held_low_is_not_lifted_and_held_high_is_success():
    low = (_obj(0, (1.2, 1.0), z=0.5), OBJECTS[1])
    high = (_obj(0, (1.2, 1.0), z=1.1), OBJECTS[1])
    frames = [(_scene(ASKED, visible=(0,), solver=NEAR_DUCK), 0), (_scene(30, held=0, objects=low), -1)]
    stage, funnel = _play(_lift(), frames + [(_scene(60, objects=low), -1)])
    assert stage == "not_lifted" and funnel.saw and funnel.approached and funnel.aimed and funnel.grabbed
    assert _play(_lift(), frames + [(_scene(35, held=0, objects=high), -1)])[0] == "success"


def test_holding_an_x_outranks_a_later_wrong_grab():
    frames = [(_scene(ASKED, held=0), -1), (_scene(20), -1), (_scene(30, held=1), -1)]
    stage, funnel = _play(_lift(), frames)
    assert stage == "not_lifted" and funnel.grabbed_wrong  # Lift lost on the mug, but the duck was held


def test_position_carried_but_not_placed_then_placed():
    frames = [(_scene(ASKED, visible=(0,), held=0), -1), (_scene(40), -1)]
    assert _play(_position(), frames)[0] == "not_placed"
    by_bed = (_obj(0, (6.5, 2.0)), OBJECTS[1])  # 0.5 m from the bed's footprint
    assert _play(_position(), frames[:1] + [(_scene(30, objects=by_bed), -1)])[0] == "success"


def _go(targets, ref):
    return Go(instruction=Instruction("go", target=ref), time_limit_s=1.0, delay_steps=DELAY, targets=targets)


def test_go_stages():
    duck = _go(("object:0",), DUCK)
    assert _play(duck, [(_scene(ASKED), -1), (_scene(45), -1)])[0] == "never_saw"
    assert _play(duck, [(_scene(ASKED, visible=(0,)), -1), (_scene(45), -1)])[0] == "not_approached"
    assert (
        _play(duck, [(_scene(ASKED, visible=(0,)), -1), (_scene(20, solver=(6.0, 5.2)), -1)])[0] == "success"
    )
    bed = _go(("furniture:0",), Ref("furniture", "bed"))
    stage, funnel = _play(bed, [(_scene(ASKED, furniture=(0,)), -1), (_scene(45), -1)])
    assert stage == "not_approached" and funnel.saw_referent is True
    # A landmark is never ray-tested for sight: its episodes start at the approach.
    stage, funnel = _play(_go(("door:0",), Ref("landmark", "door")), [(_scene(ASKED), -1), (_scene(45), -1)])
    assert stage == "not_approached" and funnel.saw_referent is None


def _colour():
    return Colour(
        instruction=Instruction("colour", target=DUCK),
        time_limit_s=1.0,
        delay_steps=DELAY,
        answers=frozenset({"red"}),
    )


@pytest.mark.parametrize(
    "said, stage",
    [
        ((), "no_answer"),
        (((5, "red"),), "no_answer"),  # before the question: not an answer to it
        (((20, "yes"),), "wrong_kind"),
        (((20, "it is blue"),), "wrong_answer"),
        (((20, "red"),), "success"),
    ],
)
def test_question_stages(said, stage):
    frames = [(_scene(ASKED), -1), (_scene(45, said=said), -1)]
    got, funnel = _play(_colour(), frames)
    assert got == stage
    assert funnel.answer == next((t for s, t in said if s > ASKED), "")


def test_colour_notes_whether_the_x_was_ever_seen():
    frames = [(_scene(ASKED), -1), (_scene(20, visible=(0,)), -1), (_scene(30, said=((25, "blue"),)), -1)]
    assert _play(_colour(), frames)[1].saw_referent is True
    assert _play(_colour(), frames[:1] + frames[2:])[1].saw_referent is False
    # "Is there a train?" in a room without one: nothing to see.
    train = Existence(
        instruction=Instruction("existence", target=Ref("object", "train")),
        time_limit_s=1.0,
        delay_steps=DELAY,
        answer=False,
    )
    stage, funnel = _play(train, [(_scene(ASKED, visible=(0, 1)), -1), (_scene(30, said=((25, "no"),)), -1)])
    assert stage == "success" and funnel.saw_referent is None


def test_view_miss_by_hand():
    deg = math.degrees
    # One metre ahead and one down from a level view: 45 degrees, all of it pitch.
    angle, yaw, pitch, distance = view_miss((0.0, 0.0, 1.2), 0.0, 0.0, (1.0, 0.0, 0.2))
    assert (deg(angle), deg(yaw), deg(pitch), distance) == pytest.approx((45.0, 0.0, -45.0, math.sqrt(2)))
    # One metre ahead and one to the left (+y, headings turn left) at eye height: 45 degrees of yaw, -.
    angle, yaw, pitch, _ = view_miss((0.0, 0.0, 1.2), 0.0, 0.0, (1.0, 1.0, 1.2))
    assert (deg(angle), deg(yaw), deg(pitch)) == pytest.approx((45.0, -45.0, 0.0))
    # Looking straight at it, facing +y and pitched down 45 degrees.
    angle, yaw, pitch, _ = view_miss((0.0, 0.0, 1.0), math.pi / 2, -math.pi / 4, (0.0, 1.0, 0.0))
    assert (angle, yaw, pitch) == pytest.approx((0.0, 0.0, 0.0), abs=1e-6)
    # The bearing wraps: facing yaw 3.0 rad, a point at bearing -3.0 rad is 0.28 rad to the left.
    _, yaw, _, _ = view_miss((0.0, 0.0, 1.0), 3.0, 0.0, (math.cos(-3.0), math.sin(-3.0), 1.0))
    assert yaw == pytest.approx(6.0 - 2 * math.pi)


def test_aim_keeps_the_closest_look_while_near_an_x():
    near = NEAR_DUCK  # (6.0, 4.5): the duck's centre (6, 6, 0.1) is 1.5 m ahead (+y) and 1.1 m down
    down = -math.atan2(1.1, 1.5)
    frames = [
        (_scene(ASKED, visible=(0,)), -1),  # far: no aim measured
        (_scene(20, solver=near, yaw=math.pi / 2), -1),  # facing it, level: it is 36 degrees below
        (_scene(21, solver=near, yaw=math.pi / 2 + 0.1, pitch=down, visible=(0,)), -1),  # 0.1 rad left of it
        (_scene(22, solver=near, yaw=0.0, pitch=down), -1),  # turned away
        (_scene(40, solver=(6.0, 5.9 - APPROACH_M - 0.5)), -1),  # walked off: not a near step
    ]
    stage, funnel = _play(_lift(), frames)
    assert stage == "not_aimed"
    aim = funnel.aim
    assert (aim["near_steps"], aim["in_view_steps"]) == (3, 1)
    assert aim["closest_deg"] == pytest.approx(math.degrees(0.1) * math.cos(down), abs=0.05)
    assert aim["yaw_deg"] == pytest.approx(math.degrees(0.1), abs=0.01)  # the duck is to the right: +
    assert aim["pitch_deg"] == pytest.approx(0.0, abs=0.01)
    assert aim["range_m"] == pytest.approx(math.hypot(1.5, 1.1), abs=1e-3)
    # Never near: no aim; and a question has none.
    assert _play(_lift(), frames[:1])[1].aim is None
    assert _play(_colour(), [(_scene(ASKED, solver=near), -1)])[1].aim is None


def test_aim_summary_reads_the_episodes_that_never_aimed():
    def aim(closest, yaw, pitch, near_steps=10, in_view=5):
        return {
            "near_steps": near_steps,
            "in_view_steps": in_view,
            "closest_deg": closest,
            "yaw_deg": yaw,
            "pitch_deg": pitch,
            "range_m": 1.5,
        }

    rows = [
        {"aim": None, "stage": "never_saw"},
        {"aim": aim(2.0, 1.0, -1.0), "stage": "success"},
        {"aim": aim(10.0, -4.0, -9.0, in_view=0), "stage": "not_aimed"},
        {"aim": aim(20.0, 6.0, -19.0, in_view=10), "stage": "not_aimed"},
    ]
    summary = aim_summary(rows)
    assert (summary["near"], summary["not_aimed"]) == (3, 2)
    assert summary["not_aimed_median"] == {
        "closest_deg": 15.0,
        "abs_yaw_deg": 5.0,
        "pitch_deg": -14.0,
        "range_m": 1.5,
        "in_view_share": 0.5,
    }
    assert aim_summary(rows[:1]) is None
    assert aim_summary(rows[:2]) == {"near": 1, "not_aimed": 0}


def test_funnel_counts_and_table():
    counts = funnel_counts("lift", ["never_saw", "success", "never_saw"])
    assert list(counts) == list(STAGES["lift"]) and counts["never_saw"] == 2 and sum(counts.values()) == 3
    with pytest.raises(ValueError, match=r"\['wrong_kind'\] are not stages of 'lift'"):
        funnel_counts("lift", ["wrong_kind"])
    with pytest.raises(ValueError, match="probe kind 'jump'"):
        funnel_counts("jump", [])
    tasks = {
        "lift": {"episodes": 3, "funnel": counts},
        "colour": {
            "episodes": 2,
            "funnel": funnel_counts("colour", ["no_answer", "success"]),
            "saw_referent": {"saw": 1, "episodes": 2},
        },
    }
    table = funnel_table(tasks)
    assert "| lift | 3 | 2 | 0 | 0 | 0 | 0 | 0 | - | 1 |" in table
    assert "| colour | 2 | 1 | 0 | 0 | 1 | 1/2 |" in table
    assert funnel_table({}) == ""


def test_a_funnel_judges_only_probe_tasks():
    from sim.tasks import Bring

    task = Bring(instruction=Instruction("bring", target=DUCK), time_limit_s=1.0, targets=("object:0",))
    with pytest.raises(ValueError, match="ProbeFunnel task: 'bring'"):
        ProbeFunnel(task)
