"""The two-avatar world: determinism, walls, bad actions, grasping every type, observations."""

from __future__ import annotations

import numpy as np
import pytest
from sim_rooms import hand_room, one_object_room

from sim import AvatarAction, Playroom, SimConfig, sample_room
from sim.bench import random_actions
from sim.catalogue import SMALL_OBJECTS
from sim.room_spec import ObjectSpec


@pytest.fixture(scope="module")
def world():
    w = Playroom(SimConfig())
    yield w
    w.close()


def _rollout(world, spec, actions):
    frames, states = [], []
    world.reset(spec)
    for a in actions:
        obs = world.step(a)
        frames.append(np.concatenate([obs["solver"].rgb, obs["setter"].rgb]))
        states.append(world.get_state())
    return frames, states


def test_same_room_and_actions_give_bit_identical_frames_and_states(world):
    spec = sample_room(11)
    actions = random_actions(np.random.default_rng(3), 60)
    frames_a, states_a = _rollout(world, spec, actions)
    frames_b, states_b = _rollout(Playroom(SimConfig()), spec, actions)
    for k, (fa, fb) in enumerate(zip(frames_a, frames_b, strict=True)):
        np.testing.assert_array_equal(fa, fb, err_msg=f"frame {k}")
    for sa, sb in zip(states_a, states_b, strict=True):
        for key in sa:
            np.testing.assert_array_equal(sa[key], sb[key], err_msg=key)


def test_avatar_driven_into_a_wall_for_300_steps_stays_inside(world):
    spec = hand_room(solver=((7.0, 3.0), 0.0))  # facing the east wall at x = 8
    world.reset(spec)
    for _ in range(300):
        obs = world.step({"solver": AvatarAction(move=1), "setter": AvatarAction(move=6, look=(0.2, 0))})
    for role in ("solver", "setter"):
        x, y = obs[role].pose.pos_m
        assert spec.contains(x, y, margin=0.2), (role, x, y)


@pytest.mark.parametrize(
    ("action", "field"),
    [
        ({"move": 9}, "move"),
        ({"move": -1}, "move"),
        ({"move": 1.0}, "move"),
        ({"look": (float("nan"), 0.0)}, "look"),
        ({"look": (2.0, 0.0)}, "look"),
        ({"look": (0.1, 0.2, 0.3)}, "look"),
        ({"look": "left"}, "look"),
        ({"grab": 2}, "grab"),
        ({"say": 5}, "say"),
        ({"jump": True}, "unknown fields"),
        ("forward", "AvatarAction"),
    ],
)
def test_invalid_actions_raise_and_leave_the_world_unchanged(world, action, field):
    world.reset(hand_room())
    world.step({"solver": AvatarAction(move=1)})
    before = world.get_state()
    step = world.step_count
    with pytest.raises(ValueError, match=field):
        world.step({"setter": AvatarAction(move=1), "solver": action})
    after = world.get_state()
    for key in before:
        np.testing.assert_array_equal(before[key], after[key], err_msg=key)
    assert world.step_count == step


def test_unknown_role_is_rejected(world):
    world.reset(hand_room())
    with pytest.raises(ValueError, match="unknown roles"):
        world.step({"referee": AvatarAction()})


def _grab_carry_lift(world, type_):
    """Looks down at the object, grabs it, carries it 1 m, looks up; returns (held, heights, moved)."""
    world.reset(one_object_room(type_, size="large"))
    start = world.object_position(0).copy()
    obs = None
    for _ in range(45):  # pitch down until the reticle is on the object
        obs = world.step({"solver": AvatarAction(look=(0.0, -0.5))})
        if obs["solver"].grasp_target == 0:
            break
    assert obs["solver"].grasp_target == 0, f"{type_}: never under the reticle"
    obs = world.step({"solver": AvatarAction(grab=True)})
    assert obs["solver"].held == 0
    for _ in range(15):  # carry it 1 m to the side
        obs = world.step({"solver": AvatarAction(move=3)})
    for _ in range(40):  # look up
        obs = world.step({"solver": AvatarAction(look=(0.0, 1.0))})
    return obs["solver"].held, world.object_position(0), start


@pytest.mark.parametrize("type_", SMALL_OBJECTS)
def test_every_object_type_can_be_grabbed_carried_and_lifted_above_1m(world, type_):
    held, pos, start = _grab_carry_lift(world, type_)
    assert held == 0
    assert pos[2] > 1.0, f"{type_} only reached {pos[2]:.2f} m"
    assert np.linalg.norm(pos[:2] - start[:2]) > 0.5


def test_drop_releases_the_object_to_the_floor(world):
    _grab_carry_lift(world, "rubber duck")
    world.step({"solver": AvatarAction(grab=True)})
    for _ in range(45):
        obs = world.step({})
    assert obs["solver"].held == -1
    assert world.object_position(0)[2] < 0.15  # fell from above 1 m back to the floor (maybe on its side)


def test_observations_carry_rgb_speech_and_privileged_data(world):
    obs = world.reset(one_object_room("rubber duck", distance_m=3.0))
    assert obs["solver"].rgb.shape == (72, 96, 3) and obs["solver"].rgb.dtype == np.uint8
    assert obs["solver"].visible == (0,)  # the duck is 3 m ahead
    assert obs["setter"].visible == ()  # the setter faces away
    obs = world.step({"setter": AvatarAction(say="lift the duck")})
    assert obs["solver"].heard == "lift the duck" and obs["setter"].heard == ""
    assert world.transcript == [(1, "setter", "lift the duck")]
    obs = world.step({})
    assert obs["solver"].heard == ""


def test_grasp_target_is_outlined_in_the_image(world, room_with_duck):
    world.reset(room_with_duck)
    for _ in range(45):
        obs = world.step({"solver": AvatarAction(look=(0.0, -0.5))})
        if obs["solver"].grasp_target == 0:
            break
    outlined = obs["solver"].rgb
    assert (outlined == 255).all(axis=2).sum() >= 20  # a white rectangle
    plain = world.render_view("solver", (96, 72))
    assert not (plain == 255).all(axis=2).any()


def test_one_view_config_skips_the_setter_render():
    world = Playroom(SimConfig(rendered_roles=("solver",)))
    obs = world.reset(hand_room())
    assert obs["setter"].rgb is None and obs["solver"].rgb is not None
    world.close()


def test_viewer_size_renders_larger_views():
    world = Playroom(SimConfig(viewer_size=(320, 240)))
    world.reset(hand_room())
    assert world.render_view("overhead").shape == (240, 320, 3)
    assert world.render_view("setter").shape == (240, 320, 3)
    with pytest.raises(ValueError, match="view"):
        world.render_view("ceiling")
    world.close()


@pytest.mark.parametrize("type_", ["rubber duck", "plane", "basketball"])
def test_a_carried_object_walked_into_a_wall_stays_inside_the_room(world, type_):
    spec = hand_room(
        objects=(ObjectSpec(type_, "red", "large", (6.9, 3.0, 0.001), 0.0, "floor"),),
        solver=((6.0, 3.0), 0.0),
    )
    obs = world.reset(spec)
    for _ in range(45):
        obs = world.step({"solver": AvatarAction(look=(0.0, -0.5))})
        if obs["solver"].grasp_target == 0:
            break
    world.step({"solver": AvatarAction(grab=True)})
    for _ in range(30):
        world.step({"solver": AvatarAction(look=(0.0, 0.6))})
    for _ in range(90):  # walk into the east wall (x = 8) and keep pushing
        obs = world.step({"solver": AvatarAction(move=1)})
    assert obs["solver"].held == 0
    assert world.scene().objects[0].centre_m[0] < 8.0 - 0.05  # in front of the wall, not in it
    walls = {g for g in range(world.model.ngeom) if (world.model.geom(g).name or "").startswith("wall_")}
    for c in world.data.contact[: world.data.ncon]:
        if c.geom1 in walls or c.geom2 in walls:
            assert c.dist > -0.01, c.dist  # touching at most, never pushed through


def test_set_state_resumes_a_run_exactly(world):
    spec = sample_room(4)
    actions = random_actions(np.random.default_rng(9), 40)
    world.reset(spec)
    for a in actions[:20]:
        world.step(a)
    saved = world.get_state()
    for a in actions[20:]:
        first = world.step(a)
    final = world.get_state()
    world.reset(spec)
    world.set_state(saved)
    for a in actions[20:]:
        second = world.step(a)
    np.testing.assert_array_equal(first["solver"].rgb, second["solver"].rgb)
    for key, value in final.items():
        np.testing.assert_array_equal(value, world.get_state()[key], err_msg=key)
    assert first["solver"].held == second["solver"].held and world.step_count == 40
    with pytest.raises(ValueError, match="qpos"):
        world.set_state({**saved, "qpos": np.zeros(3)})
