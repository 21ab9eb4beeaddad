"""The scripted players play every prompt as itself: the five games judged beside the first twelve, and
freestyle, which has no program judge."""

from __future__ import annotations

import numpy as np
import pytest
from test_tasks_helpers import obj, scene

from sim import Playroom, SimConfig
from sim.prompts import PROMPT_KINDS, PROMPTS
from sim.sampling import sample_room
from sim.scripted import ScriptedSetter, ScriptedSolver, play_episode
from sim.scripted.choosing import feasible

NEW_GAMES = ("push object", "arrange", "say what you see", "describe location", "do two things in a row")


@pytest.fixture(scope="module")
def world():
    w = Playroom(SimConfig(rendered_roles=()))
    yield w
    w.close()


def _play(world, prompt: str, seed: int):
    setter = ScriptedSetter(np.random.default_rng(seed))
    solver = ScriptedSolver(np.random.default_rng(seed + 1000))
    setter.reset(prompt)
    solver.reset()
    result = play_episode(world, setter, solver, max_steps=3600, room=sample_room(seed))
    return setter, result


@pytest.mark.parametrize("prompt", NEW_GAMES)
def test_each_new_game_is_played_as_itself_and_won(world, prompt):
    wins = 0
    for seed in (1, 2):
        setter, result = _play(world, prompt, seed)
        assert setter.instruction.kind == PROMPT_KINDS[prompt], setter.text
        assert result.verdict is not None, setter.text  # judged (a verdict still pending at 2 min loses)
        wins += result.success
    assert wins >= 1, prompt


def test_freestyle_is_asked_and_played_but_not_judged(world):
    setter, result = _play(world, "freestyle activity", 3)
    assert setter.instruction.kind == "freestyle" and setter.text
    assert setter.task is None and result.verdict is None
    assert result.steps == 3600  # the paper's full 2 minutes: nobody ends it


def test_a_room_that_holds_no_such_game_is_refused_by_name():
    one = scene([obj(0)])
    assert not feasible("arrange", one) and not feasible("push object", one)
    assert feasible("say what you see", one) and feasible("lift", one)
    assert all(isinstance(feasible(p, one), bool) for p in PROMPTS)
