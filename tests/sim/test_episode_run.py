"""`sim.episode_run.EpisodeRun`, the loop under `training.rollout` and `sim.scripted.play_episode`: each step
goes to `record` before it is played, with every role's parsed action and the judge's state."""

from __future__ import annotations

import pytest

from sim import Playroom, SimConfig
from sim.actions import NOOP, AvatarAction
from sim.episode_run import EpisodeRun


@pytest.fixture(scope="module")
def world():
    return Playroom(SimConfig(rendered_roles=()))


def test_record_takes_every_step_before_it_is_played(world):
    taken = []

    def record(observations, actions, state):
        taken.append((world.step_count, dict(actions), state))

    def judge(scene):
        return scene.step >= 3, (True if scene.step >= 3 else None), f"step {scene.step}"

    run = EpisodeRun(world, 10, judge, observations=world.reset(seed=0), record=record)
    run.play({"setter": _Sayer(), "solver": _Idle()})
    assert [(step, state) for step, _, state in taken] == [(0, "step 0"), (1, "step 1"), (2, "step 2")]
    assert taken[0][1] == {"setter": AvatarAction(say="hi"), "solver": NOOP}
    assert (run.played, run.reason, run.success, run.success_step) == (3, "success", True, 3)


def test_the_observations_of_the_reset_are_required(world):
    with pytest.raises(ValueError, match="observations"):
        EpisodeRun(world, 3)


class _Sayer:
    def act(self, observation, scene):
        return AvatarAction(say="hi") if scene.step == 0 else None


class _Idle:
    def act(self, observation, scene):
        return None
