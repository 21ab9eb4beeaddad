"""The `SceneState` of a room before anything moves, computed from its `RoomSpec` without physics.

Setups (`make_probe`) and `task_for` resolve references ("the duck on the table") against it, and tests
check probe conditions on it. It matches `Playroom.scene()` at reset up to settling: object boxes are the
same local boxes (`sim.shapes` extents at their size) turned by their yaw; no contacts are reported.
"""

from __future__ import annotations

import math

from sim.catalogue import CONTAINERS, FURNITURE_SIZE_SCALE, SIZE_SCALE
from sim.mjcf import EYE_HEIGHT_M
from sim.room_spec import RoomSpec, feature_centre
from sim.sampling import furniture_surfaces
from sim.scene import Landmark, SceneAvatar, SceneFurniture, SceneObject, SceneState
from sim.shape_registry import get_shape


def scene_of_room(spec: RoomSpec) -> SceneState:
    """Returns the scene of a room at reset: objects where the spec puts them, nothing held or touching."""
    objects = []
    for i, o in enumerate(spec.objects):
        half = get_shape(o.type).half_extents * SIZE_SCALE[o.size]
        hx, hy, h = float(half[0]), float(half[1]), float(half[2])  # the third extent is the full height
        c, s = abs(math.cos(o.yaw_rad)), abs(math.sin(o.yaw_rad))
        ex, ey = c * hx + s * hy, s * hx + c * hy
        x, y, z = o.pos_m
        objects.append(
            SceneObject(
                i,
                o.type,
                o.colour,
                o.size,
                (x, y, z),
                (x, y, z + h / 2),
                (x - ex, y - ey, z),
                (x + ex, y + ey, z + h),
            )
        )
    furniture, landmarks = furniture_of(spec), landmarks_of(spec)
    avatars = {
        role: SceneAvatar(role, a.pos_m, a.yaw_rad, 0.0, (a.pos_m[0], a.pos_m[1], EYE_HEIGHT_M))
        for role, a in spec.avatars.items()
    }
    return SceneState(
        step=0,
        time_s=0.0,
        room_size_m=spec.size_m,
        notch_m=spec.notch_m,
        objects=tuple(objects),
        furniture=furniture,
        landmarks=landmarks,
        avatars=avatars,
    )


def furniture_of(spec: RoomSpec) -> tuple[SceneFurniture, ...]:
    """Returns the furniture of a room as scene entities (they never move, so reset and live agree)."""
    furniture = []
    for i, f in enumerate(spec.furniture):
        half = get_shape(f.type).half_extents * FURNITURE_SIZE_SCALE[f.size]
        hx, hy, h = float(half[0]), float(half[1]), float(half[2])
        c, s = abs(math.cos(f.yaw_rad)), abs(math.sin(f.yaw_rad))
        ex, ey = c * hx + s * hy, s * hx + c * hy
        surfaces = tuple(((r.x0, r.y0, r.x1, r.y1), z) for r, z, _, _ in furniture_surfaces(f))
        lo, hi = (f.pos_m[0] - ex, f.pos_m[1] - ey, 0.0), (f.pos_m[0] + ex, f.pos_m[1] + ey, h)
        furniture.append(
            SceneFurniture(
                i, f.type, f.colour, f.size, f.pos_m, f.yaw_rad, lo, hi, surfaces, f.type in CONTAINERS
            )
        )
    return tuple(furniture)


def landmarks_of(spec: RoomSpec) -> tuple[Landmark, ...]:
    """Returns the doors, windows and wall shelves of a room, numbered per kind in spec order."""
    counts: dict[str, int] = {}
    landmarks = []
    for feature in spec.features:
        k = counts.get(feature.kind, 0)
        counts[feature.kind] = k + 1
        landmarks.append(Landmark(feature.kind, k, feature_centre(spec, feature), feature.wall))
    return tuple(landmarks)
