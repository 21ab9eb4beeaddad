"""The scripted solver: path planning, every instruction kind on hand-built rooms, determinism, bad words."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from sim_rooms import hand_room, one_object_room

from sim import Playroom, SimConfig
from sim.actions import AvatarAction
from sim.instructions import Instruction, Ref
from sim.relations import distance_to, is_under, rests_on
from sim.room_spec import FurnitureSpec, ObjectSpec
from sim.scene import SceneState
from sim.scripted import ScriptedSolver, SolverConfig
from sim.scripted.navigation import Goal, OccupancyGrid, plan_path

DUCK = ObjectSpec("rubber duck", "red", "medium", (6.5, 3.0, 0.001), 0.3, "floor")
BALL = ObjectSpec("football", "blue", "medium", (1.0, 6.5, 0.001), 0.3, "floor")
DUCK2 = ObjectSpec("rubber duck", "yellow", "medium", (3.0, 5.0, 0.001), 0.0, "floor")
CONFIGS = {
    "perfect": SolverConfig.perfect(),
    "default": SolverConfig(),
    "watch": SolverConfig(fetch="watch"),
}


@pytest.fixture(scope="module")
def world():
    w = Playroom(SimConfig(rendered_roles=()))
    yield w
    w.close()


def _run(world, spec, instruction, config, seed=0, max_steps=1800):
    """Plays the solver alone on a structured instruction; returns (final scene, actions, solver)."""
    obs = world.reset(spec)
    solver = ScriptedSolver(np.random.default_rng(seed), config)
    solver.instruct(instruction)
    actions = []
    for _ in range(max_steps):
        action = solver.act(obs["solver"], world.scene(obs))
        actions.append(action)
        obs = world.step({"solver": action})
        if not solver.busy:
            break
    return world.scene(obs), actions, solver


def _solver_xy(scene: SceneState):
    return scene.avatars["solver"].pos_m


def _near(scene, index, key, radius=1.0):
    o = scene.objects[index]
    return distance_to(scene, o.centre_m[0], o.centre_m[1], key) <= radius


CASES = {
    "go": (
        Instruction("go", target=Ref("object", "rubber duck")),
        lambda s: distance_to(s, *_solver_xy(s), "object:0") <= 1.0,
    ),
    "go_furniture": (
        Instruction("go", target=Ref("furniture", "storage box")),
        lambda s: distance_to(s, *_solver_xy(s), "furniture:1") <= 1.0,
    ),
    "lift": (
        Instruction("lift", target=Ref("object", "rubber duck")),
        lambda s: s.avatars["solver"].held == 0 and s.objects[0].centre_m[2] > 1.0,
    ),
    "position": (
        Instruction("position", target=Ref("object", "rubber duck"), reference=Ref("object", "football")),
        lambda s: _near(s, 0, "object:1"),
    ),
    "put_on": (
        Instruction(
            "put_on", target=Ref("object", "rubber duck"), reference=Ref("furniture", "dining table")
        ),
        lambda s: rests_on(s.objects[0], s.furniture[0]),
    ),
    "put_under": (
        Instruction(
            "put_under", target=Ref("object", "rubber duck"), reference=Ref("furniture", "dining table")
        ),
        lambda s: is_under(s.objects[0], s.furniture[0]),
    ),
    "bring": (
        Instruction("bring", target=Ref("object", "football")),
        lambda s: math.dist(s.objects[1].centre_m[:2], s.avatars["setter"].pos_m) <= 1.0,
    ),
    "touch": (
        Instruction("touch", target=Ref("object", "rubber duck"), reference=Ref("furniture", "storage box")),
        lambda s: s.touching("object:0", "furniture:1") or s.avatars["solver"].held == 0,
    ),
}


@pytest.mark.parametrize("config", sorted(CONFIGS))
@pytest.mark.parametrize("case", sorted(CASES))
def test_solver_carries_out_each_instruction_kind(world, case, config):
    instruction, done = CASES[case]
    scene, actions, _ = _run(world, hand_room(objects=(DUCK, BALL)), instruction, CONFIGS[config], seed=3)
    assert done(scene), f"{case} ({config}) not done after {len(actions)} steps"


def test_lift_takes_the_named_colour_not_the_nearer_distractor(world):
    spec = hand_room(objects=(DUCK, BALL, DUCK2))  # the yellow duck is nearer the solver
    scene, _, _ = _run(
        world, spec, Instruction("lift", target=Ref("object", "rubber duck", "red")), SolverConfig()
    )
    assert scene.avatars["solver"].held == 0 and scene.objects[0].centre_m[2] > 1.0


def _first_fetch_action(world, config):
    """The solver's first action on "lift the duck" with the duck already its grasp target 1.6 m ahead."""
    obs = world.reset(one_object_room("rubber duck", distance_m=1.6))
    for _ in range(30):  # look down until the duck is under the reticle
        if obs["solver"].grasp_target == 0:
            break
        obs = world.step({"solver": AvatarAction(look=(0.0, -0.5))})
    assert obs["solver"].grasp_target == 0
    solver = ScriptedSolver(np.random.default_rng(3), config)
    solver.instruct(Instruction("lift", target=Ref("object", "rubber duck")))
    return solver.act(obs["solver"], world.scene(obs))


def test_watching_grabs_from_where_it_stands_instead_of_walking_on(world):
    assert SolverConfig().fetch == "walk-then-aim"
    walk = _first_fetch_action(world, SolverConfig.perfect())
    assert not walk.grab and walk.move != 0  # walks on to about 0.8 m first
    assert _first_fetch_action(world, replace(SolverConfig.perfect(), fetch="watch")).grab


def _approach(world, config):
    """Lifts the red duck; returns (steps to the grab that took, distance then, share of the steps from the
    instruction to the grab with the duck in view)."""
    obs = world.reset(hand_room(objects=(DUCK, BALL)))
    solver = ScriptedSolver(np.random.default_rng(3), config)
    solver.instruct(Instruction("lift", target=Ref("object", "rubber duck")))
    seen = []
    for step in range(1800):
        scene = world.scene(obs)
        seen.append(0 in obs["solver"].visible)
        action = solver.act(obs["solver"], scene)
        obs = world.step({"solver": action})
        if action.grab and world.scene(obs).avatars["solver"].held == 0:
            cam = scene.avatars["solver"].camera_pos_m
            return step, math.dist(cam, scene.objects[0].centre_m), sum(seen) / len(seen)
    raise AssertionError("never grabbed the duck")


def test_watching_keeps_the_object_in_view_and_grabs_it_sooner(world):
    walk_steps, walk_m, walk_seen = _approach(world, SolverConfig.perfect())
    steps, m, seen = _approach(world, replace(SolverConfig.perfect(), fetch="watch"))
    assert steps < walk_steps and m > walk_m and seen > walk_seen
    assert seen > 0.9  # (the grab is from up to the reach, 2 m, to the surface the grasp ray hits)
    with pytest.raises(ValueError, match="SolverConfig.fetch: 'run'; allowed: walk-then-aim, watch"):
        SolverConfig(fetch="run")


class _Walk:
    """A skill that yields numbered moves and records how far it got."""

    def __init__(self, steps):
        self.steps, self.taken, self.closed = steps, 0, False

    def __iter__(self):
        return self

    def __next__(self):
        if self.taken == self.steps:
            raise StopIteration(True)
        self.taken += 1
        return AvatarAction(move=1)

    def close(self):
        self.closed = True


def _drive(targets, held_after_grab):
    """Runs `_watching` over a body whose grasp target is `targets[t]` at step t and whose aim at the object
    says look (0.3, -0.4); a grab takes only if `held_after_grab`. Returns (actions, result, the walk)."""
    from types import SimpleNamespace

    from sim.scripted.skills import _watching

    body = SimpleNamespace(
        obs=SimpleNamespace(held=-1, grasp_target=targets[0], pose=None),
        motor=SimpleNamespace(aim=lambda pose, point: ((0.3, -0.4), 0.0)),
        scene=SimpleNamespace(objects=[SimpleNamespace(centre_m=(1.0, 1.0, 0.1))]),
    )
    walk = _Walk(len(targets))
    skill, actions = _watching(body, walk, 0), []
    try:
        action = next(skill)
        for t in range(1, 100):
            actions.append(action)
            held = 0 if action.grab and held_after_grab else body.obs.held
            body.obs = SimpleNamespace(held=held, grasp_target=targets[min(t, len(targets) - 1)], pose=None)
            action = skill.send(None)
    except StopIteration as stop:
        return actions, stop.value, walk
    raise AssertionError("never ended")


def test_watching_pitches_the_walk_and_grabs_only_while_the_object_is_the_target():
    actions, held, walk = _drive([-1, -1, 0, 0, -1, -1], held_after_grab=True)
    assert [a.grab for a in actions] == [False, False, True] and held and walk.closed
    assert [(a.move, a.look) for a in actions[:2]] == [(1, (0.0, -0.4))] * 2  # the walk's move, pitched
    # A grab that does not take (the agent's action, not the expert's, was played): grab is labelled while
    # the object is the target, and the walk goes on from where it was when it is not.
    actions, held, walk = _drive([-1, 0, 0, 1, -1, -1], held_after_grab=False)
    assert [a.grab for a in actions] == [False, True, True] + [False] * 5 and not held
    assert walk.taken == walk.steps


@pytest.mark.parametrize(
    ("instruction", "answers"),
    [
        (Instruction("colour", target=Ref("object", "football")), {"blue"}),
        (Instruction("existence", target=Ref("object", "football")), {"yes"}),
        (Instruction("existence", target=Ref("object", "rocket")), {"no"}),
        (Instruction("count", target=Ref("object", "rubber duck")), {"two", "2"}),
    ],
)
def test_questions_are_answered_in_words(world, instruction, answers):
    spec = hand_room(objects=(DUCK, BALL, DUCK2))
    for config in CONFIGS.values():
        obs = world.reset(spec)
        solver = ScriptedSolver(np.random.default_rng(1), config)
        solver.instruct(instruction)
        said = ""
        for _ in range(200):
            action = solver.act(obs["solver"], world.scene(obs))
            obs = world.step({"solver": action})
            if action.say:
                said = action.say
                break
        assert set(said.split()) & answers, (instruction.kind, said)


def test_path_goes_around_a_table_between_solver_and_target(world):
    table = FurnitureSpec("dining table", "blue", "large", 0, (4.0, 3.0), 0.0)  # free-standing, 1.0 x 1.54 m
    obs = world.reset(hand_room(objects=(DUCK,), furniture=(table,)))
    scene = world.scene(obs)
    grid = OccupancyGrid(scene)
    path = plan_path(grid, (2.0, 3.0), Goal.point(6.0, 3.0, 0.2), grid.soft_costs(scene, "solver"))
    lo, hi = scene.furniture[0].aabb_min_m, scene.furniture[0].aabb_max_m
    for a, b in zip(path, path[1:], strict=False):
        assert grid.line_free(a, b) or a == path[0]
        for t in np.linspace(0, 1, 20):
            x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
            assert not (lo[0] - 0.25 < x < hi[0] + 0.25 and lo[1] - 0.25 < y < hi[1] + 0.25), (x, y)
    assert math.dist(path[-1], (6.0, 3.0)) <= 0.3
    scene, actions, _ = _run(
        world, hand_room(objects=(DUCK,), furniture=(table,)), CASES["go"][0], SolverConfig()
    )
    assert distance_to(scene, *_solver_xy(scene), "object:0") <= 1.0
    assert len(actions) < 400


def test_same_seeds_give_the_same_actions(world):
    spec = hand_room(objects=(DUCK, BALL))
    instruction = CASES["position"][0]
    _, a, _ = _run(world, spec, instruction, SolverConfig(), seed=7, max_steps=300)
    _, b, _ = _run(world, spec, instruction, SolverConfig(), seed=7, max_steps=300)
    _, c, _ = _run(world, spec, instruction, SolverConfig(), seed=8, max_steps=300)
    assert a == b
    assert a != c


GARBLED = [
    "",
    "   ",
    "liftt teh dcuk",
    "xyzzy plugh",
    "a" * 10_000,
    "🦆🦆 lift 🦆",
    "\x00\n\t",
    "lift the " * 2000,
]


def test_garbled_words_never_raise(world):
    obs = world.reset(hand_room(objects=(DUCK, BALL)))
    solver = ScriptedSolver(np.random.default_rng(0), SolverConfig())
    for text in GARBLED:
        obs = world.step({"setter": {"say": text}, "solver": solver.act(obs["solver"], world.scene(obs))})
        for _ in range(3):
            obs = world.step({"solver": solver.act(obs["solver"], world.scene(obs))})


def test_bad_config_values_name_the_field():
    with pytest.raises(ValueError, match="noise_probability"):
        SolverConfig(noise_probability=1.5)
    with pytest.raises(ValueError, match="reaction_delay_steps"):
        SolverConfig(reaction_delay_steps=(5, 2))


def _until_said(world, spec, instruction, config, seed=1, max_steps=400):
    """Plays a question; returns (what was said, yaw turned in radians before it, was X in view then)."""
    obs = world.reset(spec)
    solver = ScriptedSolver(np.random.default_rng(seed), config)
    solver.instruct(instruction)
    turned, yaw = 0.0, obs["solver"].pose.yaw_rad
    for _ in range(max_steps):
        action = solver.act(obs["solver"], world.scene(obs))
        if action.say:
            return action.say, turned, obs["solver"]
        obs = world.step({"solver": action})
        turned += abs((obs["solver"].pose.yaw_rad - yaw + math.pi) % (2 * math.pi) - math.pi)
        yaw = obs["solver"].pose.yaw_rad
    raise AssertionError(f"{instruction.kind}: no answer in {max_steps} steps")


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_existence_and_count_answers_follow_a_look_around(world, config):
    spec = hand_room(objects=(DUCK, BALL, DUCK2))
    cfg = CONFIGS[config]
    # "no" and counts come after a full turn on the spot: the view has shown the whole room.
    for instruction in (
        Instruction("existence", target=Ref("object", "rocket")),
        Instruction("count", target=Ref("object", "rubber duck")),
    ):
        said, turned, _ = _until_said(world, spec, instruction, cfg)
        assert turned >= 2 * math.pi - 0.1, (instruction.kind, said, turned)
    # "yes" as soon as an X has been in view a few steps: before the turn is over, with the X in view.
    said, turned, obs = _until_said(
        world, spec, Instruction("existence", target=Ref("object", "football")), cfg
    )
    assert said == "yes" or "yes" in said.split()
    assert turned < 2 * math.pi and 1 in obs.visible


def test_colour_answers_are_given_with_the_thing_in_view(world):
    spec = hand_room(objects=(DUCK, BALL))
    said, _, obs = _until_said(
        world,
        spec,
        Instruction("colour", target=Ref("object", "football")),
        SolverConfig.perfect(),
        max_steps=900,
    )
    assert "blue" in said.split() and 1 in obs.visible
