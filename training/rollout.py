"""Playing episodes: players act in a `sim.Playroom`, a task judges, and every step becomes a recording.

The bridge between the simulator and the recordings schema lives here (neither may import the other):
`step_message` turns one observation step into a `recordings.protocol.Step`, `run_episode` drives the
loop. Used by demonstration generation, probe evaluation and, later, the agent server.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from recordings import protocol
from sim.actions import NOOP, AvatarAction
from sim.room_spec import ROLES
from sim.scene import SceneState
from sim.world import AvatarObservation, Playroom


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


def role_info(player: object, kind: str = "scripted") -> protocol.RoleInfo:
    """Returns who played a role, for the episode header."""
    name = getattr(player, "name", type(player).__name__)
    checkpoint = getattr(player, "checkpoint_sha256", None)
    return protocol.RoleInfo(
        kind="policy" if checkpoint else kind, name=str(name), checkpoint_sha256=checkpoint
    )


def start_message(
    world: Playroom,
    session_id: str,
    episode_id: int,
    roles: dict[str, protocol.RoleInfo],
    prompt: str = "",
    modifier: str = "",
    seeds: dict[str, int] | None = None,
) -> protocol.EpisodeStart:
    """Returns the header of an episode that starts in the world's current room."""
    width, height = world.config.view_size
    return protocol.EpisodeStart(
        session_id=session_id,
        episode_id=episode_id,
        room_seed=world.spec.seed if world.spec.seed is not None else -1,
        roomspec_json=world.spec.to_json(),
        prompt=prompt,
        modifier=modifier,
        roles=roles,
        nq=world.model.nq,
        nv=world.model.nv,
        cameras=tuple(r for r in ROLES if r in world.config.rendered_roles),
        frame_height=height,
        frame_width=width,
        start_time_unix_s=time.time(),
        seeds=dict(seeds or {}),
    )


def step_message(
    episode_id: int,
    world: Playroom,
    observations: dict[str, AvatarObservation],
    actions: dict[str, AvatarAction],
    task_check: str | None = None,
) -> protocol.Step:
    """Returns the record of one step: the observation at step t and the actions taken from it."""
    avatars = {}
    for role in ROLES:
        obs, act = observations[role], actions[role]
        avatars[role] = protocol.AvatarState(
            move=act.move,
            look=np.asarray(act.look, dtype=np.float32),
            grab=act.grab,
            say=act.say,
            held=obs.held,
            pos_m=np.array([*obs.pose.pos_m, obs.pose.camera_pos_m[2]], dtype=np.float32),
            yaw_rad=float(obs.pose.yaw_rad),
            pitch_rad=float(obs.pose.pitch_rad),
            visible=np.asarray(obs.visible, dtype=np.int16),
        )
    frames = {role: observations[role].rgb for role in ROLES if observations[role].rgb is not None}
    return protocol.Step(
        episode_id=episode_id,
        step=world.step_count,
        sim_time_s=world.time_s,
        qpos=world.data.qpos.copy(),
        qvel=world.data.qvel.copy(),
        avatars=avatars,
        task_check=task_check,
        frames=frames,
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


def noop_actions() -> dict[str, AvatarAction]:
    """Returns a no-op action for every role."""
    return {role: NOOP for role in ROLES}
