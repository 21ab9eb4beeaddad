"""`PlayroomEnv`: the Gymnasium view of a Playroom from the solver's seat, with a pluggable setter."""

from __future__ import annotations

import string
from collections.abc import Callable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sim.actions import MOVES, AvatarAction
from sim.config import SimConfig
from sim.room_spec import RoomSpec
from sim.world import AvatarObservation, Playroom

TEXT_CHARSET = string.ascii_letters + string.digits + string.punctuation + " "
"""Characters the observation's text may contain; anything else heard is replaced by a space."""
TEXT_MAX_CHARS = 256

Setter = Callable[[AvatarObservation, Playroom], AvatarAction | Mapping | None]
"""A setter policy: (its observation, the world) -> its action for this step."""
RewardFn = Callable[[Playroom], tuple[float, bool]]
"""A task check: world -> (reward, terminated)."""


def idle_setter(observation: AvatarObservation, world: Playroom) -> None:
    """Returns no action: a setter that stands still and says nothing."""
    return None


class SayOnce:
    """A setter that says one instruction at a given step and then stands still."""

    def __init__(self, text: str, at_step: int = 0) -> None:
        if not isinstance(text, str) or not text:
            raise ValueError(f"SayOnce.text: {text!r}; need a non-empty string")
        self.text, self.at_step = text, at_step

    def __call__(self, observation: AvatarObservation, world: Playroom) -> AvatarAction | None:
        """Returns the utterance on its step, else nothing."""
        return AvatarAction(say=self.text) if world.step_count == self.at_step else None


class PlayroomEnv(gym.Env):
    """The solver's Gymnasium environment: 96x72 RGB plus the setter's words, the paper's action space.

    Observation: {"rgb": (72, 96, 3) uint8, "text": the setter's latest utterance (persists until the next)}.
    Action: {"move": 0-8, "look": (dx, dy) in [-1, 1], "grab": 0/1, "say": text}; held for
    `config.action_repeat` observation steps (grab and say act on the first only). Reward comes from an
    optional `reward_fn` (the task issue adds the paper's probe tasks); episodes truncate at
    `config.episode_limit_s`. `reset(options={"room": RoomSpec | JSON})` replays a given room; otherwise the
    room seed is drawn from the env's `np_random`, so `reset(seed=s)` is deterministic.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        config: SimConfig | None = None,
        setter: Setter = idle_setter,
        reward_fn: RewardFn | None = None,
        render_mode: str | None = None,
    ) -> None:
        self.config = config or SimConfig()
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}; allowed: None, 'rgb_array'")
        self.render_mode = render_mode
        self.setter, self.reward_fn = setter, reward_fn
        self.world = Playroom(self.config)
        width, height = self.config.view_size
        self.observation_space = spaces.Dict(
            {
                "rgb": spaces.Box(0, 255, (height, width, 3), dtype=np.uint8),
                "text": spaces.Text(TEXT_MAX_CHARS, min_length=0, charset=TEXT_CHARSET),
            }
        )
        self.action_space = spaces.Dict(
            {
                "move": spaces.Discrete(len(MOVES)),
                "look": spaces.Box(-1.0, 1.0, (2,), dtype=np.float32),
                "grab": spaces.Discrete(2),
                "say": spaces.Text(64, min_length=0, charset=string.ascii_lowercase + " "),
            }
        )
        self._text = ""
        self._setter_obs: AvatarObservation | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode in a new room and returns (observation, info)."""
        super().reset(seed=seed)
        options = options or {}
        room = options.get("room")
        if room is None:
            room_seed = int(self.np_random.integers(2**31 - 1))
            observations = self.world.reset(seed=room_seed)
        else:
            spec = RoomSpec.from_json(room) if isinstance(room, str | bytes) else room
            observations = self.world.reset(spec)
        self._text = ""
        return self._package(observations)

    def step(self, action):
        """Applies the solver's action (and the setter's) and returns the Gymnasium 5-tuple."""
        solver = AvatarAction.parse(action, who="action")
        reward, terminated = 0.0, False
        for k in range(self.config.action_repeat):
            setter = self.setter(self._setter_obs, self.world)
            act = solver if k == 0 else AvatarAction(move=solver.move, look=solver.look)
            observations = self.world.step({"solver": act, "setter": setter})
            if self.reward_fn is not None:
                r, terminated = self.reward_fn(self.world)
                reward += float(r)
            if terminated:
                break
        obs, info = self._package(observations)
        truncated = not terminated and self.world.time_s >= self.config.episode_limit_s - 1e-9
        return obs, reward, terminated, truncated, info

    def render(self):
        """Returns the overhead map at the viewer size (or the observation size)."""
        if self.render_mode == "rgb_array":
            return self.world.render_view("overhead")
        return None

    def close(self) -> None:
        """Frees rendering resources."""
        self.world.close()

    def _package(self, observations: dict[str, AvatarObservation]):
        solver = observations["solver"]
        self._setter_obs = observations["setter"]
        if solver.heard:
            self._text = solver.heard
        text = "".join(c if c in TEXT_CHARSET else " " for c in self._text[:TEXT_MAX_CHARS])
        info = {
            "step": self.world.step_count,
            "room_seed": self.world.spec.seed,
            "heard": solver.heard,
            "pose": solver.pose,
            "held": solver.held,
            "grasp_target": solver.grasp_target,
            "visible": solver.visible,
            "visible_furniture": solver.visible_furniture,
        }
        return {"rgb": solver.rgb, "text": text}, info


if "Playroom-v0" not in gym.registry:
    gym.register("Playroom-v0", entry_point="sim.env:PlayroomEnv")
