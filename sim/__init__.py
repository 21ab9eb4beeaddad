"""The MuJoCo Playroom: procedural L-shaped rooms, toys and furniture, two avatars, headless rendering.

`Playroom` is the two-avatar simulation; `PlayroomEnv` the Gymnasium view of it from the solver's seat
(registered as "Playroom-v0"); `sample_room(seed)` draws a `RoomSpec`. The names below load on first
use, so `import sim.cli` (the `playroom` command's parser) does not pay for importing MuJoCo.
"""

import importlib
import os

# Headless by default: EGL (Mesa's software rasterizer where there is no GPU). Must precede `import mujoco`.
os.environ.setdefault("MUJOCO_GL", "egl")

_EXPORTS = {
    "MOVES": "sim.actions",
    "NOOP": "sim.actions",
    "AvatarAction": "sim.actions",
    "SimConfig": "sim.config",
    "PlayroomEnv": "sim.env",
    "RoomSpec": "sim.room_spec",
    "sample_room": "sim.sampling",
    "sample_room_from": "sim.sampling",
    "AvatarObservation": "sim.world",
    "AvatarPose": "sim.world",
    "Playroom": "sim.world",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    """Returns a public name of the package, importing its module on first use."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
