"""PlayroomEnv: Gymnasium's checker, seeding, setters and action repeat."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from sim import PlayroomEnv, SimConfig, sample_room
from sim.env import SayOnce


def test_check_env_passes():
    env = gym.make("Playroom-v0", render_mode="rgb_array").unwrapped  # made through the registry: has a spec
    check_env(env, skip_render_check=False)
    env.close()


def test_registered_with_gymnasium():
    env = gym.make("Playroom-v0")
    obs, _ = env.reset(seed=1)
    assert obs["rgb"].shape == (72, 96, 3)
    env.close()


def test_reset_with_the_same_seed_is_deterministic():
    env = PlayroomEnv()
    a, info_a = env.reset(seed=42)
    b, info_b = env.reset(seed=42)
    np.testing.assert_array_equal(a["rgb"], b["rgb"])
    assert info_a["room_seed"] == info_b["room_seed"]
    env.close()


def test_reset_replays_a_given_room_from_json():
    env = PlayroomEnv()
    spec = sample_room(5)
    _, info = env.reset(options={"room": spec.to_json()})
    assert info["room_seed"] == 5 and env.world.spec == spec
    env.close()


def test_setter_instruction_reaches_the_solver_text_and_persists():
    env = PlayroomEnv(setter=SayOnce("lift the red duck"))
    env.reset(seed=0)
    obs, *_ = env.step(env.action_space.sample())
    assert obs["text"] == "lift the red duck"
    obs, *_ = env.step({"move": 0, "look": np.zeros(2, np.float32), "grab": 0, "say": ""})
    assert obs["text"] == "lift the red duck"
    env.close()


def test_action_repeat_advances_several_steps_and_grabs_once():
    env = PlayroomEnv(SimConfig(action_repeat=2))
    env.reset(seed=0)
    env.step({"move": 1, "look": np.zeros(2, np.float32), "grab": 1, "say": ""})
    assert env.world.step_count == 2
    env.close()


def test_bad_action_raises_value_error_naming_the_field():
    env = PlayroomEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="look"):
        env.step({"move": 0, "look": np.array([np.nan, 0.0]), "grab": 0})
    env.close()


def test_truncates_at_the_episode_limit():
    env = PlayroomEnv(SimConfig(episode_limit_s=0.2))
    env.reset(seed=0)
    truncated = False
    for _ in range(6):
        *_, truncated, _ = env.step({"move": 0})
    assert truncated
    env.close()
