"""Spatial relations over a `SceneState` and what a `Ref` can mean in a room.

Shared by the tasks (which judge "put X on Y") and the scripted players (which must find "the red duck
on the table"), so that both agree on what the words mean.
"""

from __future__ import annotations

import math

from sim.instructions import Ref
from sim.scene import SceneFurniture, SceneObject, SceneState

NEAR_M = 1.0
""""Near" and "go to": within 1 m (paper, "Scripted Probe Tasks": Go and Position)."""
REST_TOLERANCE_M = 0.05
"""How far above a surface an object's bottom may be and still rest on it."""


def entity(scene: SceneState, key: str):
    """Returns the object, furniture, landmark or avatar a key names ("object:3", "door:1", "setter")."""
    if key in scene.avatars:
        return scene.avatars[key]
    kind, _, index = key.partition(":")
    i = int(index)
    if kind == "object":
        return scene.objects[i]
    if kind == "furniture":
        return scene.furniture[i]
    for lm in scene.landmarks:
        if lm.kind == kind and lm.index == i:
            return lm
    raise ValueError(f"entity key {key!r} names nothing in this room")


def horizontal_distance_to_box(x: float, y: float, lo, hi) -> float:
    """Returns the floor-plane distance from (x, y) to an axis-aligned box (0 inside its footprint)."""
    dx = max(lo[0] - x, 0.0, x - hi[0])
    dy = max(lo[1] - y, 0.0, y - hi[1])
    return math.hypot(dx, dy)


def distance_to(scene: SceneState, x: float, y: float, key: str) -> float:
    """Returns the floor-plane distance from (x, y) to an entity's footprint (a landmark's centre)."""
    e = entity(scene, key)
    if isinstance(e, SceneObject | SceneFurniture):
        return horizontal_distance_to_box(x, y, e.aabb_min_m, e.aabb_max_m)
    return math.hypot(x - e.pos_m[0], y - e.pos_m[1])


def xy_of(e) -> tuple[float, float]:
    """Returns where an entity stands on the floor plane (an object's centre, else its position)."""
    if isinstance(e, SceneObject):
        return e.centre_m[0], e.centre_m[1]
    return e.pos_m[0], e.pos_m[1]


def is_near(scene: SceneState, key: str, other: str, radius_m: float = NEAR_M) -> bool:
    """Returns whether an entity (its centre) is within `radius_m` of another's footprint, on the floor plane."""
    return key != other and distance_to(scene, *xy_of(entity(scene, key)), other) <= radius_m


def rests_on(obj: SceneObject, furniture: SceneFurniture) -> bool:
    """Returns whether an object rests on one of a furniture item's surfaces (or in it, for containers)."""
    cx, cy = obj.centre_m[0], obj.centre_m[1]
    for (x0, y0, x1, y1), z in furniture.surfaces:
        margin = 0.1  # surfaces are inset from edges; an object's centre may overhang them a little
        if x0 - margin <= cx <= x1 + margin and y0 - margin <= cy <= y1 + margin:
            if abs(obj.aabb_min_m[2] - z) <= REST_TOLERANCE_M and obj.held_by is None:
                return True
    return False


def rests_on_object(obj: SceneObject, base: SceneObject) -> bool:
    """Returns whether an object rests on top of another object."""
    over = base.aabb_min_m[0] <= obj.centre_m[0] <= base.aabb_max_m[0]
    over = over and base.aabb_min_m[1] <= obj.centre_m[1] <= base.aabb_max_m[1]
    return over and abs(obj.aabb_min_m[2] - base.aabb_max_m[2]) <= REST_TOLERANCE_M and obj.held_by is None


def is_under(obj: SceneObject, furniture: SceneFurniture) -> bool:
    """Returns whether an object is beneath a furniture item (inside its footprint, below its top)."""
    inside = furniture.aabb_min_m[0] <= obj.centre_m[0] <= furniture.aabb_max_m[0]
    inside = inside and furniture.aabb_min_m[1] <= obj.centre_m[1] <= furniture.aabb_max_m[1]
    lowest_surface = min((z for _, z in furniture.surfaces), default=furniture.aabb_max_m[2])
    return inside and obj.aabb_max_m[2] < lowest_surface - 0.02


def matches(ref: Ref, scene: SceneState) -> tuple[str, ...]:
    """Returns the keys of every entity the reference can mean, in scene order."""
    if ref.category == "landmark":
        return tuple(lm.key for lm in scene.landmarks if ref.type in (None, lm.kind))
    pool = scene.objects if ref.category == "object" else scene.furniture
    keys = []
    anchors = matches(ref.anchor, scene) if ref.anchor is not None else ()
    for e in pool:
        if ref.type is not None and e.type != ref.type:
            continue
        if ref.colour is not None and e.colour != ref.colour:
            continue
        if ref.not_colour is not None and e.colour == ref.not_colour:
            continue
        if ref.anchor is not None and not any(_related(scene, e, ref.anchor_relation, a) for a in anchors):
            continue
        keys.append(e.key)
    return tuple(keys)


def _related(scene: SceneState, e, relation: str, anchor_key: str) -> bool:
    anchor = entity(scene, anchor_key)
    if relation == "near":
        x, y = (e.centre_m[0], e.centre_m[1]) if isinstance(e, SceneObject) else e.pos_m
        return distance_to(scene, x, y, anchor_key) <= NEAR_M and anchor_key != e.key
    if not isinstance(e, SceneObject):
        return False
    if isinstance(anchor, SceneFurniture):
        if relation in ("on", "in"):
            return rests_on(e, anchor)
        return relation == "under" and is_under(e, anchor)
    if isinstance(anchor, SceneObject):
        return relation == "on" and rests_on_object(e, anchor)
    return False
