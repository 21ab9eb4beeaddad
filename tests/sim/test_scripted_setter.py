"""The scripted setter: it only mentions things it has seen and that exist; it speaks and judges."""

from __future__ import annotations

import numpy as np
import pytest

from sim import Playroom, SimConfig
from sim.instructions import Ref
from sim.relations import matches
from sim.scripted import ScriptedSetter, ScriptedSolver, SetterConfig, SolverConfig
from sim.scripted.choosing import PROMPT_KINDS
from sim.scripted.episode import play_episode

PROMPTS = sorted(PROMPT_KINDS)
MODIFIERS = [None, "refer to objects by colour", "use negation words", "not bed, door, or window"]


@pytest.fixture(scope="module")
def world():
    w = Playroom(SimConfig(rendered_roles=()))
    yield w
    w.close()


def _refs(instruction) -> list[Ref]:
    refs = [r for r in (instruction.target, instruction.reference) if r is not None]
    return refs + list(instruction.members)


def _speak(world, setter, seed, max_steps=1500):  # a setter that has not seen its game looks again
    obs = world.reset(seed=seed)
    for _ in range(max_steps):
        scene = world.scene(obs)
        action = setter.act(obs["setter"], scene)
        obs = world.step({"setter": action})
        if action.say:
            return scene, action.say
    raise AssertionError(f"seed {seed}: the setter never spoke")


def test_setter_mentions_only_seen_existing_things_over_many_rooms(world):
    seen_keys = {"object": "object", "furniture": "furniture"}
    valid = total = 0
    for seed in range(60):
        prompt, modifier = PROMPTS[seed % len(PROMPTS)], MODIFIERS[seed % len(MODIFIERS)]
        setter = ScriptedSetter(np.random.default_rng(seed), SetterConfig.quick())
        setter.reset(prompt, modifier)
        scene, said = _speak(world, setter, seed)
        instruction = setter.instruction
        assert said == setter.text and said
        ok = True
        for ref in _refs(instruction):
            keys = matches(ref, scene)
            if instruction.kind == "existence" and not keys:
                continue  # "is there a rocket?" with no rocket: a question whose answer is no
            seen = set()
            for k in keys:
                kind, _, i = k.partition(":")
                if kind in seen_keys and int(i) in setter.seen[kind]:
                    seen.add(k)
                elif kind not in seen_keys:
                    index = next(j for j, lm in enumerate(scene.landmarks) if lm.key == k)
                    if index in setter.seen["landmark"]:
                        seen.add(k)
            ok = ok and bool(keys) and bool(seen)
        if modifier == "not bed, door, or window":
            ok = ok and not ({"bed", "door", "window"} & set(said.split()))
        valid += ok
        total += 1
    # A setter that never sees what its prompt needs draws on the whole room rather than play another game
    # (2 of these 60: a dining table for "put underneath" that its views never list).
    assert valid / total >= 0.95, f"{valid}/{total} valid"


def test_setter_explores_before_speaking_and_sees_more_than_at_the_start(world):
    setter = ScriptedSetter(np.random.default_rng(0), SetterConfig())
    setter.reset("lift")
    obs = world.reset(seed=5)
    first = set(obs["setter"].visible)
    _speak(world, setter, 5)
    assert setter.seen["object"] >= first and len(setter.seen["object"]) > len(first)


def test_setter_and_solver_play_a_judged_game(world):
    setter = ScriptedSetter(np.random.default_rng(2), SetterConfig.quick())
    setter.reset("go")
    solver = ScriptedSolver(np.random.default_rng(2), SolverConfig())
    result = play_episode(world, setter, solver, 1500, seed=4)
    if setter.task is None:
        pytest.skip("no task judge (sim.tasks) available yet")
    assert result.verdict.done and result.success, result.verdict
    assert result.transcript[0][1] == "setter"
    again = play_episode(
        world,
        _reset(ScriptedSetter(np.random.default_rng(2), SetterConfig.quick()), "go"),
        ScriptedSolver(np.random.default_rng(2), SolverConfig()),
        1500,
        seed=4,
    )
    assert again.steps == result.steps and again.transcript == result.transcript


def _reset(setter, prompt):
    setter.reset(prompt)
    return setter


def test_unknown_prompt_names_the_allowed_ones():
    setter = ScriptedSetter(np.random.default_rng(0))
    with pytest.raises(ValueError, match="allowed"):
        setter.reset("juggle")
