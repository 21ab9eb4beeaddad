"""Playing episodes: players act in a `sim.Playroom`, a task judges, and every step becomes a recording.

`run_episode` drives the loop over `EpisodeRun`; each step is recorded with `recordings.capture.step_message`
(the bridge from the simulator's state to the recordings schema). Used by demonstration generation, probe
evaluation and the annotation tools; players that need no training are in `sim.players`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from recordings import protocol
from recordings.capture import step_message
from sim.actions import AvatarAction
from sim.players import Player
from sim.room_spec import ROLES
from sim.scene import SceneState
from sim.world import AvatarObservation, Playroom


@dataclass(frozen=True)
class Outcome:
    """How an episode ended."""

    steps: int
    """Observation steps played."""
    reason: str
    """One of `recordings.protocol.END_REASONS`."""
    success: bool | None
    """The task's verdict (None when no task judged it)."""
    success_step: int | None
    """Step at which the task first succeeded."""
    transcript: tuple[tuple[int, str, str], ...] = field(default_factory=tuple)
    """Every utterance as (step, role, text)."""

    def end_message(self, episode_id: int, *, verdict: bool | None) -> protocol.EpisodeEnd:
        """Returns the episode's `EpisodeEnd`: `verdict` is what the setter judged live (None: nobody did),
        `task_success` the task check's."""
        return protocol.EpisodeEnd(
            episode_id=episode_id,
            num_steps=self.steps,
            reason=self.reason,
            end_time_unix_s=time.time(),
            verdict=verdict,
            success_step=self.success_step,
            task_success=self.success,
        )


Judge = Callable[[SceneState], tuple[bool, bool | None, str]]
"""A task check: scene -> (done, success, state text)."""


class EpisodeRun:
    """One episode played a step at a time: `observe` (judge the current state), then `step` (act).

    `run_episode` is the loop over it for players that act alone; driving several runs side by side lets
    their players act together (`training.probe_eval` batches trained solvers over episodes this way).
    `observations` are the reset's (or the previous step's); `episode` is an optional
    `recordings.writer.EpisodeWriter` that receives every step. The caller ends the recording.
    `linger_steps` plays on that many steps after the judge's verdict (not past `max_steps`), the verdict
    kept: demonstrations then show what a player does once a task is over (say nothing more).
    """

    def __init__(
        self,
        world: Playroom,
        max_steps: int,
        judge: Judge | None = None,
        episode=None,
        episode_id: int = 0,
        observations: dict[str, AvatarObservation] | None = None,
        linger_steps: int = 0,
    ) -> None:
        if observations is None:
            raise ValueError("run_episode: pass the observations returned by world.reset()")
        if linger_steps < 0:
            raise ValueError(f"EpisodeRun.linger_steps: {linger_steps}; need >= 0")
        self.linger_left: int | None = None
        """Steps still to play after the verdict (None until the judge has said done)."""
        self.linger_steps = linger_steps
        self.world, self.max_steps, self.judge = world, max_steps, judge
        self.episode, self.episode_id = episode, episode_id
        self.observations = observations
        self.scene: SceneState | None = None
        """The scene of the current observations, once `observe` has looked at them."""
        self.played = 0
        self.success: bool | None = None
        self.success_step: int | None = None
        self.reason = "timeout"
        self.state: str | None = None
        self.over = False

    def observe(self) -> bool:
        """Judges the current state; returns whether the episode goes on (then `step` must follow)."""
        if self.over:
            return False
        scene = self.scene = self.world.scene(self.observations)
        last = self.played >= self.max_steps  # judged once more after the last step, then it is over
        if self.linger_left is not None:  # the verdict is in: play on without judging again
            self.linger_left -= 1
            self.over = last or self.linger_left < 0
            return not self.over
        if self.judge is not None:
            done, self.success, self.state = self.judge(scene)
            if not last and self.success and self.success_step is None:
                self.success_step = scene.step
            if done:
                self.reason = "success" if self.success else "failure"
                if self.linger_steps and not last:
                    self.linger_left = self.linger_steps - 1
                    return True
                self.over = True
                return False
            if last and self.success is None:
                self.success = False
        self.over = last
        return not last

    def step(self, actions: dict[str, AvatarAction | None]) -> None:
        """Plays one step of every role's action (None: a no-op), recording it."""
        if self.over or self.scene is None:
            raise RuntimeError("EpisodeRun.step: call observe() first, and only while it returns True")
        parsed = {role: AvatarAction.parse(actions[role]) for role in ROLES}
        if self.episode is not None:
            self.episode.add_step(
                step_message(self.episode_id, self.world, self.observations, parsed, self.state)
            )
        self.observations = self.world.step(parsed)
        self.played += 1
        self.scene = None

    def play(self, players: dict[str, Player]) -> Outcome:
        """Plays to the end with players that act one at a time; returns the outcome."""
        while self.observe():
            self.step({role: players[role].act(self.observations[role], self.scene) for role in ROLES})
        return self.outcome()

    def outcome(self) -> Outcome:
        """Returns how the episode went (its final state once `observe` has returned False)."""
        return Outcome(
            self.world.step_count, self.reason, self.success, self.success_step, tuple(self.world.transcript)
        )


def run_episode(
    world: Playroom,
    players: dict[str, Player],
    max_steps: int,
    judge: Judge | None = None,
    episode=None,
    episode_id: int = 0,
    observations: dict[str, AvatarObservation] | None = None,
    linger_steps: int = 0,
) -> Outcome:
    """Plays from the world's current state until the judge says done (and `linger_steps` more) or
    `max_steps` pass.

    `observations` are the reset's (or the previous step's); `episode` is an optional
    `recordings.writer.EpisodeWriter` that receives every step. The caller ends the recording.
    """
    run = EpisodeRun(world, max_steps, judge, episode, episode_id, observations, linger_steps)
    return run.play(players)
