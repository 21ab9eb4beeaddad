"""A simulated episode as protocol messages: who played, the episode header and one `Step` per step.

The bridge from the simulator's state to the recordings schema, below both `training` (demonstrations,
probes) and `agent_server` (live sessions). `recordings` may not import `sim`, so the world, observations
and actions are read by the attributes `sim.Playroom`, `sim.AvatarObservation` and `sim.AvatarAction`
have; `World`, `Observation` and `Action` below name them, and tests/test_schema_agreement.py checks that
a real Playroom's messages carry its state.
"""

from __future__ import annotations

import time
from typing import Any, Protocol

import numpy as np

from recordings.protocol import ROLES, AvatarState, EpisodeStart, RoleInfo, Step


class World(Protocol):
    """What is read of a `sim.Playroom`."""

    spec: Any
    """The room (`sim.RoomSpec`): `seed` (None if built by hand) and `to_json()`."""
    config: Any
    """`sim.SimConfig`: `view_size` (width, height) and `rendered_roles`."""
    model: Any
    """The MuJoCo model: `nq`, `nv`."""
    data: Any
    """The MuJoCo data: `qpos`, `qvel`."""
    step_count: int
    time_s: float


class Observation(Protocol):
    """What is read of a `sim.AvatarObservation`."""

    held: int
    pose: Any
    """`pos_m`, `camera_pos_m`, `yaw_rad`, `pitch_rad`."""
    visible: Any
    rgb: np.ndarray | None


class Action(Protocol):
    """What is read of a `sim.AvatarAction`."""

    move: int
    look: tuple[float, float]
    grab: bool
    say: str


def role_info(player: object, kind: str = "scripted") -> RoleInfo:
    """Returns who played a role, for the episode header (a player with a checkpoint is a policy)."""
    name = getattr(player, "name", type(player).__name__)
    checkpoint = getattr(player, "checkpoint_sha256", None)
    return RoleInfo(kind="policy" if checkpoint else kind, name=str(name), checkpoint_sha256=checkpoint)


def start_message(
    world: World,
    session_id: str,
    episode_id: int,
    roles: dict[str, RoleInfo],
    prompt: str = "",
    modifier: str = "",
    seeds: dict[str, int] | None = None,
) -> EpisodeStart:
    """Returns the header of an episode that starts in the world's current room."""
    width, height = world.config.view_size
    return EpisodeStart(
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
    world: World,
    observations: dict[str, Observation],
    actions: dict[str, Action],
    task_check: str | None = None,
) -> Step:
    """Returns the record of one step: the observation at step t and the actions taken from it."""
    avatars = {}
    for role in ROLES:
        obs, act = observations[role], actions[role]
        avatars[role] = AvatarState(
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
    return Step(
        episode_id=episode_id,
        step=world.step_count,
        sim_time_s=world.time_s,
        qpos=world.data.qpos.copy(),
        qvel=world.data.qvel.copy(),
        avatars=avatars,
        task_check=task_check,
        frames=frames,
    )
