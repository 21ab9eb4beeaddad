"""Where to put a held object for each kind of placement, and where to stand to put it there.

A held object's centre rides on the view axis, `reach` from the head pivot, so holding it at height z
needs pitch asin((z - eye) / reach) and puts it `reach * cos(pitch)` ahead of the avatar's centre. Each
target point therefore fixes a stand point on any side of it; a side is usable when the stand point, and
an approach point a little further back (where the object is lowered or raised before moving in), are
free floor.
"""

from __future__ import annotations

import math

from sim.relations import entity
from sim.scene import SceneFurniture, SceneObject, SceneState
from sim.scripted.motor import hold_reach_m, pitch_for_height
from sim.scripted.navigation import OccupancyGrid

APPROACH_BACK_M = 0.5
"""How far behind the stand point the object is brought to the target's height."""
NEAR_GAP_M = 0.35
"""Gap between a "near" target point and the reference's footprint."""
_SIDEWAYS = ((0.0, 0.0), (math.pi / 4, 1.0), (-math.pi / 4, 1.0), (math.pi / 2, 2.0), (-math.pi / 2, 2.0))
_DIRECTIONS = tuple((math.cos(k * math.pi / 8), math.sin(k * math.pi / 8)) for k in range(16))

Target = tuple[tuple[float, float, float], tuple[float, float]]  # (point, unit vector toward the stand)


def stand_points(
    grid: OccupancyGrid,
    scene: SceneState,
    role: str,
    targets: list[Target],
    hold_m: float,
    pitch_limit_rad: float,
) -> list[tuple[tuple[float, float, float], tuple[float, float], tuple[float, float]]]:
    """Returns usable (target, stand, approach) triples, nearest approach to the avatar first."""
    reach = hold_reach_m(hold_m)
    me = scene.avatars[role].pos_m
    others = [a.pos_m for r, a in scene.avatars.items() if r != role]
    out = []
    for point, (u0, v0) in targets:
        pitch = pitch_for_height(point[2], reach, pitch_limit_rad * 0.95)
        h = reach * math.cos(pitch)
        # Straight on first; from the side when that floor is taken (the cost keeps straight-on preferred).
        for turn, penalty in _SIDEWAYS:
            c, s = math.cos(turn), math.sin(turn)
            ux, uy = c * u0 - s * v0, s * u0 + c * v0
            stand = (point[0] + ux * h, point[1] + uy * h)
            approach = (stand[0] + ux * APPROACH_BACK_M, stand[1] + uy * APPROACH_BACK_M)
            if not (grid.free(*stand) and grid.free(*approach) and grid.line_free(approach, stand)):
                continue
            if any(math.dist(stand, o) < 0.7 or math.dist(approach, o) < 0.6 for o in others):
                continue
            out.append((math.dist(me, approach) + penalty, point, stand, approach))
            break
    out.sort(key=lambda t: t[0])
    return [(p, s, a) for _, p, s, a in out]


def footprint(e) -> tuple[tuple[float, float], tuple[float, float]]:
    """Returns the (lo, hi) floor-plane box of an object or furniture item."""
    return (e.aabb_min_m[0], e.aabb_min_m[1]), (e.aabb_max_m[0], e.aabb_max_m[1])


def _exit(lo, hi, u) -> float:
    """Returns how far a ray from the box centre along u runs before leaving the box."""
    hx, hy = (hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2
    tx = hx / abs(u[0]) if abs(u[0]) > 1e-9 else math.inf
    ty = hy / abs(u[1]) if abs(u[1]) > 1e-9 else math.inf
    return min(tx, ty)


def floor_free(scene: SceneState, x: float, y: float, margin_m: float) -> bool:
    """Returns whether a floor point is inside the room and clear of furniture by `margin_m`."""
    w, d = scene.room_size_m
    nw, nd = scene.notch_m
    if not (margin_m <= x <= w - margin_m and margin_m <= y <= d - margin_m):
        return False
    if x > w - nw - margin_m and y > d - nd - margin_m:
        return False
    for f in scene.furniture:
        lo, hi = footprint(f)
        if lo[0] - margin_m < x < hi[0] + margin_m and lo[1] - margin_m < y < hi[1] + margin_m:
            return False
    return True


def near_targets(scene: SceneState, key: str, held: SceneObject) -> list[Target]:
    """Returns floor points just outside a reference's footprint, one per side."""
    lo, hi = footprint(entity(scene, key))
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    z = _half_height(held) + 0.04
    out = []
    for gap in (NEAR_GAP_M, 2 * NEAR_GAP_M):
        for u in _DIRECTIONS:
            t = _exit(lo, hi, u) + gap
            x, y = cx + u[0] * t, cy + u[1] * t
            if floor_free(scene, x, y, 0.2):
                out.append(((x, y, z), u))
    return out


def floor_targets(scene: SceneState, x: float, y: float, held: SceneObject) -> list[Target]:
    """Returns a floor point, approachable from every side."""
    z = _half_height(held) + 0.04
    return [((x, y, z), u) for u in _DIRECTIONS]


def on_targets(scene: SceneState, key: str, held: SceneObject) -> list[Target]:
    """Returns points just above a reference's top surface (or inside a container), one per side."""
    e = entity(scene, key)
    half = _half_height(held)
    radius = max(held.aabb_max_m[0] - held.aabb_min_m[0], held.aabb_max_m[1] - held.aabb_min_m[1]) / 2
    if isinstance(e, SceneFurniture):
        if not e.surfaces:
            return []
        (x0, y0, x1, y1), z = max(e.surfaces, key=lambda s: s[1])
        top = (e.aabb_max_m[2] + 0.05) if e.container else z + 0.08
    else:
        x0, y0, x1, y1 = e.aabb_min_m[0], e.aabb_min_m[1], e.aabb_max_m[0], e.aabb_max_m[1]
        top = e.aabb_max_m[2] + 0.05
    inset = min(radius * 0.5 + 0.04, (x1 - x0) / 2, (y1 - y0) / 2)
    lo, hi = (x0 + inset, y0 + inset), (x1 - inset, y1 - inset)
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    out = []
    for u in _DIRECTIONS:
        t = 0.5 * _exit(lo, hi, u)  # halfway from the centre to the edge nearest the stand
        out.append(((cx + u[0] * t, cy + u[1] * t, top + half), u))
        out.append(((cx, cy, top + half), u))
    return out


def under_targets(scene: SceneState, key: str, held: SceneObject) -> list[Target]:
    """Returns low points inside a furniture footprint, a little in from the side one stands at."""
    e = entity(scene, key)
    lo, hi = footprint(e)
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    z = _half_height(held) + 0.02
    out = []
    for u in _DIRECTIONS:
        t = max(0.0, _exit(lo, hi, u) - 0.3)
        out.append(((cx + u[0] * t, cy + u[1] * t, z), u))
    return out


def touch_targets(scene: SceneState, key: str, held: SceneObject) -> list[Target]:
    """Returns points on a reference's boundary at a height the held object can press against."""
    e = entity(scene, key)
    lo, hi = footprint(e)
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    if isinstance(e, SceneFurniture):
        z = min(e.aabb_max_m[2] + _half_height(held) - 0.04, 1.1)
    else:
        z = max(e.centre_m[2], _half_height(held) + 0.02)
    out = []
    for u in _DIRECTIONS:
        t = max(0.0, _exit(lo, hi, u) - 0.04)
        out.append(((cx + u[0] * t, cy + u[1] * t, z), u))
    return out


def _half_height(o: SceneObject) -> float:
    return (o.aabb_max_m[2] - o.aabb_min_m[2]) / 2


def push_targets(scene: SceneState, key: str, held: SceneObject, directions) -> list[Target]:
    """Returns, per push direction, the point on an object's near side (opposite the direction) at a height
    the held object can press against, facing back toward where the pusher stands."""
    e = entity(scene, key)
    lo, hi = footprint(e)
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    z = max(e.centre_m[2], _half_height(held) + 0.02)
    out = []
    for dx, dy in directions:
        u = (-dx, -dy)
        t = max(0.0, _exit(lo, hi, u) - 0.04)
        out.append(((cx + u[0] * t, cy + u[1] * t, z), u))
    return out
