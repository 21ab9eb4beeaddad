"""Episode loop: `run_episode` and the `EpisodeRun` stepper it is built on judge, step and end alike."""

from __future__ import annotations

import pytest

from sim import Playroom, SimConfig
from sim.actions import AvatarAction
from sim.players import IdlePlayer
from training.rollout import EpisodeRun, run_episode


@pytest.fixture(scope="module")
def world():
    return Playroom(SimConfig(rendered_roles=()))


class Walker:
    name = "walker"

    def act(self, observation, scene):
        return AvatarAction(move=1)


def _judge_at(step, success):
    def judge(scene):
        return scene.step >= step, (success if scene.step >= step else None), f"step {scene.step}"

    return judge


def test_an_episode_ends_when_its_judge_says_done(world):
    observations = world.reset(seed=0)
    players = {"setter": IdlePlayer(), "solver": Walker()}
    outcome = run_episode(world, players, 50, _judge_at(7, True), observations=observations)
    assert (outcome.steps, outcome.reason, outcome.success, outcome.success_step) == (7, "success", True, 7)
    observations = world.reset(seed=0)
    outcome = run_episode(world, players, 50, _judge_at(4, False), observations=observations)
    assert (outcome.steps, outcome.reason, outcome.success) == (4, "failure", False)


def test_an_unjudged_or_undecided_episode_times_out(world):
    players = {"setter": IdlePlayer(), "solver": Walker()}
    outcome = run_episode(world, players, 5, observations=world.reset(seed=0))
    assert (outcome.steps, outcome.reason, outcome.success) == (5, "timeout", None)
    undecided = run_episode(world, players, 5, _judge_at(99, True), observations=world.reset(seed=0))
    assert (undecided.steps, undecided.reason, undecided.success) == (5, "timeout", False)
    # judged once more after the last step: a task won by it still counts, as success, not as a timeout
    late = run_episode(world, players, 5, _judge_at(5, True), observations=world.reset(seed=0))
    assert (late.steps, late.reason, late.success, late.success_step) == (5, "success", True, None)


def test_stepping_a_run_out_of_turn_is_an_error(world):
    run = EpisodeRun(world, 3, observations=world.reset(seed=0))
    with pytest.raises(RuntimeError, match="observe"):
        run.step({"setter": None, "solver": None})
    assert run.observe()
    run.step({"setter": None, "solver": None})
    with pytest.raises(RuntimeError, match="observe"):
        run.step({"setter": None, "solver": None})
    with pytest.raises(ValueError, match="observations"):
        EpisodeRun(world, 3)


def test_lingering_plays_on_after_the_verdict_and_keeps_it(world):
    players = {"setter": IdlePlayer(), "solver": Walker()}
    outcome = run_episode(
        world, players, 50, _judge_at(7, True), observations=world.reset(seed=0), linger_steps=5
    )
    assert (outcome.steps, outcome.reason, outcome.success, outcome.success_step) == (12, "success", True, 7)
    # never past the limit
    short = run_episode(
        world, players, 9, _judge_at(7, False), observations=world.reset(seed=0), linger_steps=5
    )
    assert (short.steps, short.reason, short.success) == (9, "failure", False)
    with pytest.raises(ValueError, match="linger_steps"):
        EpisodeRun(world, 5, observations=world.reset(seed=0), linger_steps=-1)
