"""Hand-built `SceneState`s for the task tests (no tests here; shared by test_tasks_*.py)."""

from __future__ import annotations

from sim.scene import Landmark, SceneAvatar, SceneFurniture, SceneObject, SceneState


def obj(i, type_="rubber duck", colour="red", xy=(3.0, 3.0), z=0.0, half=0.1, height=0.2, held_by=None):
    """Returns an object standing at (x, y, z) with a square footprint of half-width `half`."""
    x, y = xy
    return SceneObject(
        i,
        type_,
        colour,
        "medium",
        (x, y, z),
        (x, y, z + height / 2),
        (x - half, y - half, z),
        (x + half, y + half, z + height),
        held_by,
    )


def furn(i, type_="dining table", colour="blue", lo=(4.0, 0.0), hi=(5.0, 1.4), height=0.75, surfaces=None):
    """Returns a furniture item with footprint lo-hi and (by default) one surface on top."""
    if surfaces is None:
        surfaces = (((lo[0] + 0.05, lo[1] + 0.05, hi[0] - 0.05, hi[1] - 0.05), height),)
    pos = ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2)
    return SceneFurniture(i, type_, colour, "medium", pos, 0.0, (*lo, 0.0), (*hi, height), surfaces)


def avatar(role, xy, yaw=0.0, held=-1):
    """Returns an avatar standing at `xy`."""
    return SceneAvatar(role, xy, yaw, 0.0, (xy[0], xy[1], 1.2), held)


def scene(objects=(), furniture=(), landmarks=None, solver=(1.0, 1.0), setter=(7.0, 1.0), **fields):
    """Returns a scene in an 8 x 8 m room; `solver`/`setter` are positions or `SceneAvatar`s."""
    if landmarks is None:
        landmarks = (Landmark("door", 0, (0.0, 4.0, 1.05), 5), Landmark("shelf", 0, (4.0, 0.15, 1.0), 0))
    avatars = {
        role: a if isinstance(a, SceneAvatar) else avatar(role, a)
        for role, a in (("solver", solver), ("setter", setter))
    }
    base = {"step": 0, "time_s": 0.0}
    base.update(fields)
    base["time_s"] = base["step"] / 30
    return SceneState(
        room_size_m=(8.0, 8.0),
        notch_m=(2.0, 2.0),
        objects=tuple(objects),
        furniture=tuple(furniture),
        landmarks=tuple(landmarks),
        avatars=avatars,
        **base,
    )
