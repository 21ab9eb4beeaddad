"""An agent that acts at 15 Hz: each action held for `repeat` observation steps, and checkpoints that say so.

Paper, appendix "GAIL and Interactive Training" ("GAIL Data Processing"): "When executing the agent, the
actions were sampled by the agent at 15 frames per second, with each action repeated for two time steps in
a row" (and appendix "Outputs": "motor actions were produced at 15 frames per second and repeated for two
steps in a row to reach 30 frames per second"). A GAIL run with `GailTrainConfig.action_repeat` n trains
on demonstrations strided by n; played at 30 Hz its agent would see its world at twice the pace it learned.

The rules, shared by the online actors (`training.rl.interactive`) and the probe evaluation
(`training.probe_eval`), are `sim.env.PlayroomEnv`'s: move and look are held for the n steps; grab (a
toggle) and speech act on the first only (`held`). What the other player says during the held steps is
not lost: it is joined onto the next observation the agent sees (`with_heard`), as the strided
demonstrations join it (`recordings.unroll.apply_stride`).

A checkpoint directory records its agent's repeat in `acting.json` (`write_action_repeat`; the GAIL
learner and probe actor write it beside the weights). Absent, the agent acts every step (BC checkpoints,
the bundled policies, GAIL runs from before this file existed). `at_trained_rate` wraps a loaded `Policy`
accordingly and `act_players` steps a mix of plain and wrapped policies in one batched forward.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from sim.actions import AvatarAction

if TYPE_CHECKING:
    from sim.scene import SceneState
    from sim.world import AvatarObservation
    from training.agent.policy import Policy

ACTING = "acting.json"
"""The file in a checkpoint directory that records how its agent acts."""
ACTING_FORMAT = 1
"""`acting.json`'s format version; others are refused."""


def write_action_repeat(directory: str | Path, action_repeat: int) -> None:
    """Records in a checkpoint directory that its agent holds each action `action_repeat` steps."""
    _check(action_repeat, "action_repeat")
    path = Path(directory) / ACTING
    tmp = path.with_name(f".{ACTING}.tmp")
    tmp.write_text(json.dumps({"format": ACTING_FORMAT, "action_repeat": action_repeat}), encoding="utf-8")
    tmp.replace(path)


def read_action_repeat(directory: str | Path) -> int:
    """Returns the action repeat a checkpoint directory records (1 when it has no `acting.json`)."""
    path = Path(directory) / ACTING
    if not path.is_file():
        return 1
    values = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(values, dict) or values.get("format") != ACTING_FORMAT:
        raise ValueError(
            f"{path}: format {values.get('format') if isinstance(values, dict) else values!r}; "
            f"this Playroom reads format {ACTING_FORMAT}"
        )
    repeat = values.get("action_repeat")
    _check(repeat, f"{path}: action_repeat")
    return repeat


def _check(value, name: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name}: {value!r}; need a positive integer (observation steps per action)")


def held(action: AvatarAction) -> AvatarAction:
    """Returns what `action` is on its repeated steps: its move and look; no grab toggle, no speech."""
    return AvatarAction(move=action.move, look=action.look)


def with_heard(observation: AvatarObservation, earlier: str) -> AvatarObservation:
    """Returns `observation` hearing also `earlier`, what was said on the held steps before it."""
    if not earlier:
        return observation
    heard = f"{earlier} {observation.heard}" if observation.heard else earlier
    return replace(observation, heard=heard)


class RepeatingPlayer:
    """A `Policy` that acts on every `repeat`-th step and holds its action in between (a `Player`)."""

    name = "agent"

    def __init__(self, policy: Policy, repeat: int) -> None:
        _check(repeat, "RepeatingPlayer.repeat")
        self.policy, self.repeat = policy, repeat
        self._since = 0  # observation steps since the policy last acted (0: it acts on this one)
        self._held = AvatarAction()
        self._heard = ""  # what was heard on the held steps since

    @property
    def checkpoint_sha256(self) -> str | None:
        return self.policy.checkpoint_sha256

    @property
    def last_internals(self) -> dict:
        """The policy's heads at the step it last acted on (viewers plot them)."""
        return self.policy.last_internals

    @property
    def say_repeats(self) -> bool:
        """The policy's `say_repeats` (set through the wrapper too)."""
        return self.policy.say_repeats

    @say_repeats.setter
    def say_repeats(self, value: bool) -> None:
        self.policy.say_repeats = value

    def reset(self, prompt: str = "", seed: int | None = None) -> None:
        """Starts an episode (the policy's `reset`); the first step is one the policy acts on."""
        self.policy.reset(prompt=prompt, seed=seed)
        self._since, self._held, self._heard = 0, AvatarAction(), ""

    @property
    def due(self) -> bool:
        """Whether the policy acts on the next observation."""
        return self._since == 0

    def observation(self, observation: AvatarObservation) -> AvatarObservation:
        """Returns what the policy sees on a step it acts on: `observation` with the held steps' words."""
        return with_heard(observation, self._heard)

    def acted(self, action: AvatarAction) -> AvatarAction:
        """Notes the policy's action on a step it acted on; returns it."""
        self._held, self._heard = action, ""
        self._since = (self._since + 1) % self.repeat
        return action

    def hold(self, observation: AvatarObservation) -> AvatarAction:
        """Returns the held action on a step the policy skips, keeping what it heard there."""
        self._heard = with_heard(observation, self._heard).heard
        self._since = (self._since + 1) % self.repeat
        return held(self._held)

    def act(self, observation: AvatarObservation, scene: SceneState | None = None) -> AvatarAction:
        """Returns this step's action: the policy's own on every `repeat`-th step, else the held one."""
        if not self.due:
            return self.hold(observation)
        return self.acted(self.policy.act(self.observation(observation)))


def at_trained_rate(policy: Policy, directory: str | Path) -> Policy | RepeatingPlayer:
    """Returns `policy` (loaded from checkpoint `directory`) acting at the rate it was trained at: wrapped
    in a `RepeatingPlayer` when the directory records an action repeat above 1, else itself."""
    repeat = read_action_repeat(directory)
    return policy if repeat == 1 else RepeatingPlayer(policy, repeat)


def act_players(
    players: Sequence[Policy | RepeatingPlayer], observations: Sequence[AvatarObservation]
) -> list[AvatarAction]:
    """`training.agent.policy.act_batch` for policies some of which hold their actions: those due to act
    share one batched forward, the others return their held action without one."""
    from training.agent.policy import act_batch

    due = [i for i, p in enumerate(players) if not isinstance(p, RepeatingPlayer) or p.due]
    inner = [players[i].policy if isinstance(players[i], RepeatingPlayer) else players[i] for i in due]
    seen = [
        players[i].observation(observations[i])
        if isinstance(players[i], RepeatingPlayer)
        else observations[i]
        for i in due
    ]
    acted = dict(zip(due, act_batch(inner, seen), strict=True))
    actions = []
    for i, (player, observation) in enumerate(zip(players, observations, strict=True)):
        if not isinstance(player, RepeatingPlayer):
            actions.append(acted[i])
        elif i in acted:
            actions.append(player.acted(acted[i]))
        else:
            actions.append(player.hold(observation))
    return actions
