"""Players that need no training: the `Player` interface, an idle player, a random one, a fixed speaker.

A player picks an avatar's action from its observation and the (privileged) scene, one step at a time;
scripted players (`sim.scripted`) and trained policies (`training.policies`) are players too.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from sim.actions import AvatarAction
from sim.scene import SceneState
from sim.world import AvatarObservation


class Player(Protocol):
    """Anything that picks an avatar's action from its observation and the (privileged) scene."""

    def act(self, observation: AvatarObservation, scene: SceneState) -> AvatarAction | None:
        """Returns this step's action (None for a no-op)."""


class IdlePlayer:
    """A player that does nothing (the "no-op solver" of the paper's setter offline evaluation)."""

    name = "idle"

    def act(self, observation: AvatarObservation, scene: SceneState) -> None:
        """Returns no action."""
        return None


class RandomPlayer:
    """A player that presses random keys and moves the mouse at random: the chance baseline."""

    name = "random"

    def __init__(
        self, rng: np.random.Generator, grab_probability: float = 0.02, say_probability: float = 0.005
    ):
        self.rng = rng
        self.grab_probability, self.say_probability = grab_probability, say_probability

    def act(self, observation: AvatarObservation, scene: SceneState) -> AvatarAction:
        """Returns a uniformly random move and look, a rare grab, and rarely a random colour/number word."""
        rng = self.rng
        say = ""
        if rng.random() < self.say_probability:
            say = str(rng.choice(["yes", "no", "red", "blue", "green", "one", "two", "three", "zero"]))
        return AvatarAction(
            move=int(rng.integers(9)),
            look=(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))),
            grab=bool(rng.random() < self.grab_probability),
            say=say,
        )


class SayAt:
    """A setter that stands still and says one instruction at a given step (probe tasks' setter)."""

    name = "probe-setter"

    def __init__(self, text: str, at_step: int) -> None:
        self.text, self.at_step = text, at_step

    def act(self, observation: AvatarObservation, scene: SceneState) -> AvatarAction | None:
        """Returns the utterance on its step, else nothing."""
        return AvatarAction(say=self.text) if scene.step == self.at_step else None
