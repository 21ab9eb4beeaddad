"""The MuJoCo Playroom: procedural L-shaped rooms, toys and furniture, two avatars, headless rendering.

`Playroom` is the two-avatar simulation; `PlayroomEnv` the Gymnasium view of it from the solver's seat
(registered as "Playroom-v0"); `sample_room(seed)` draws a `RoomSpec`.
"""

import os

# Headless by default: EGL (Mesa's software rasterizer where there is no GPU). Must precede `import mujoco`.
os.environ.setdefault("MUJOCO_GL", "egl")

from sim.actions import MOVES, NOOP, AvatarAction  # noqa: E402
from sim.config import SimConfig  # noqa: E402
from sim.env import PlayroomEnv  # noqa: E402
from sim.room_spec import RoomSpec  # noqa: E402
from sim.sampling import sample_room, sample_room_from  # noqa: E402
from sim.world import AvatarObservation, AvatarPose, Playroom  # noqa: E402

__all__ = [
    "MOVES",
    "NOOP",
    "AvatarAction",
    "AvatarObservation",
    "AvatarPose",
    "Playroom",
    "PlayroomEnv",
    "RoomSpec",
    "SimConfig",
    "sample_room",
    "sample_room_from",
]
