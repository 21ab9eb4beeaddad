"""Playing episodes: players act in a `sim.Playroom`, a task judges, and every step becomes a recording.

The loop is `sim.episode_run.EpisodeRun`'s; `EpisodeRun` here records each step with
`recordings.capture.step_message` (the bridge from the simulator's state to the recordings schema) and
says how the episode ended, and `run_episode` plays one to the end. Used by demonstration generation, probe
evaluation and the annotation tools; players that need no training are in `sim.players`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from recordings import protocol
from recordings.capture import step_message
from sim.episode_run import EpisodeRun as SimEpisodeRun
from sim.episode_run import Judge
from sim.players import Player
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


class EpisodeRun(SimEpisodeRun):
    """`sim.episode_run.EpisodeRun` with every step recorded into `episode` and an `Outcome` at the end.

    `episode` is an optional `recordings.writer.EpisodeWriter` that receives every step (as
    `recordings.capture.step_message` writes it, with the judge's state text as its task check); the caller
    ends the recording. The rest (`observe`, `step`, `linger_steps`) is the sim loop's.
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
        super().__init__(
            world,
            max_steps,
            judge,
            observations=observations,
            linger_steps=linger_steps,
            record=None if episode is None else self._record,
        )
        self.episode, self.episode_id = episode, episode_id

    def _record(self, observations, actions, state: str | None) -> None:
        self.episode.add_step(step_message(self.episode_id, self.world, observations, actions, state))

    def play(self, players: dict[str, Player]) -> Outcome:
        """Plays to the end with players that act one at a time; returns the outcome."""
        super().play(players)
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
