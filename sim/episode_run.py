"""`EpisodeRun`: one episode played a step at a time, the loop every offline episode runs on.

`observe` judges the current state and says whether the episode goes on; `step` plays every role's action
(handing it to `record` first). It ends when the judge says done (and `linger_steps` more) or `max_steps`
pass. `training.rollout.EpisodeRun` records each step in the recordings schema and says how the episode
ended (`Outcome`); `sim.scripted.play_episode` plays the scripted players' games on it.

The live server steps its sessions with a loop of its own (`agent_server.live_session.LiveSession.tick`):
its episodes end on a wall clock that stops while paused, or on a person's verdict, never on the check's
verdict or a step count, and it builds the check from a setter line after that step's actions are chosen
(so the step that carries the line records the check's state already).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from sim.actions import AvatarAction
from sim.players import Player
from sim.room_spec import ROLES
from sim.scene import SceneState
from sim.world import AvatarObservation, Playroom

Judge = Callable[[SceneState], tuple[bool, bool | None, str]]
"""A task check: scene -> (done, success, state text)."""
Record = Callable[[dict[str, AvatarObservation], dict[str, AvatarAction], str | None], None]
"""Takes each step before it is played: (its observations, every role's action, the judge's state text)."""


class EpisodeRun:
    """One episode played a step at a time: `observe` (judge the current state), then `step` (act).

    `play` is the loop over it for players that act alone; driving several runs side by side lets their
    players act together (`training.probe_eval` batches trained solvers over episodes this way).
    `observations` are the reset's (or the previous step's); `record`, when given, takes every step before
    it is played. `linger_steps` plays on that many steps after the judge's verdict (not past `max_steps`),
    the verdict kept: demonstrations then show what a player does once a task is over (say nothing more).
    """

    def __init__(
        self,
        world: Playroom,
        max_steps: int,
        judge: Judge | None = None,
        *,
        observations: dict[str, AvatarObservation] | None = None,
        linger_steps: int = 0,
        record: Record | None = None,
    ) -> None:
        if observations is None:
            raise ValueError("EpisodeRun: pass the observations returned by world.reset()")
        if linger_steps < 0:
            raise ValueError(f"EpisodeRun.linger_steps: {linger_steps}; need >= 0")
        self.linger_left: int | None = None
        """Steps still to play after the verdict (None until the judge has said done)."""
        self.linger_steps = linger_steps
        self.world, self.max_steps, self.judge, self.record = world, max_steps, judge, record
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

    def step(self, actions: Mapping[str, AvatarAction | None]) -> None:
        """Plays one step of every role's action (None: a no-op), recording it."""
        if self.over or self.scene is None:
            raise RuntimeError("EpisodeRun.step: call observe() first, and only while it returns True")
        parsed = {role: AvatarAction.parse(actions[role]) for role in ROLES}
        if self.record is not None:
            self.record(self.observations, parsed, self.state)
        self.observations = self.world.step(parsed)
        self.played += 1
        self.scene = None

    def play(self, players: Mapping[str, Player]) -> None:
        """Plays to the end with players that act one at a time, in `ROLES` order."""
        while self.observe():
            self.step({role: players[role].act(self.observations[role], self.scene) for role in ROLES})
