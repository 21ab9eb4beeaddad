"""Adds, moves and removes small objects in a `RoomSpec` under the sampler's rules, for probe setups.

Mirrors `sim.sampling` (a floor object keeps clear of walls, furniture, door aprons, other floor objects and
the avatars; a raised one sits inside a furniture surface or shelf board it fits under, apart from the
others there), and also keeps new floor objects from under shelves so they stay in easy reach. The result
is a valid spec whose new items interpenetrate nothing, like a sampled room. Like the sampler, adding or
recolouring refuses a pair of `sim.sampling.HELD_OUT_PAIRS` unless the caller passes `exclude` without it
(the held-out probes do, on purpose).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable

import numpy as np

from sim.catalogue import FURNITURE_SIZE_SCALE, SIZE_SCALE, SIZES
from sim.room_spec import ObjectSpec, RoomSpec, floor_contains
from sim.sampling import (
    AVATAR_RADIUS_M,
    HELD_OUT_PAIRS,
    Rect,
    checked_pairs,
    furniture_footprint,
    furniture_surfaces,
)
from sim.shape_registry import get_shape

GAP_M = 0.01
"""Clearance between things placed next to each other (`sim.sampling`'s gap)."""
FLOOR_SHARE = 0.5
"""Chance that an object placed with `where=("floor", "raised")` tries the floor first."""

Allowed = Callable[[float, float], bool]


def radius_of(type_: str, size: str) -> float:
    """Returns the radius of the disc an object's footprint fits in, at any yaw."""
    half = get_shape(type_).half_extents
    return float(math.hypot(half[0], half[1]) * SIZE_SCALE[size])


def _wall_box(wall, offset_m: float, depth_m: float, width_m: float, inset: float = 0.0) -> Rect:
    # The footprint of a box flush against a wall (as `sim.sampling` computes shelves).
    (ax, ay), (bx, by) = wall
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    nx, ny = -uy, ux
    cx, cy = ax + ux * offset_m + nx * depth_m / 2, ay + uy * offset_m + ny * depth_m / 2
    ex = abs(ux) * width_m / 2 + abs(nx) * (depth_m / 2 - inset)
    ey = abs(uy) * width_m / 2 + abs(ny) * (depth_m / 2 - inset)
    return Rect(cx - ex, cy - ey, cx + ex, cy + ey)


def furniture_rect(spec: RoomSpec, i: int) -> Rect:
    """Returns the floor footprint of furniture item `i`."""
    f = spec.furniture[i]
    hx, hy = (float(v) * FURNITURE_SIZE_SCALE[f.size] for v in get_shape(f.type).half_extents[:2])
    c, s = abs(math.cos(f.yaw_rad)), abs(math.sin(f.yaw_rad))
    ex, ey = c * hx + s * hy, s * hx + c * hy
    return Rect(f.pos_m[0] - ex, f.pos_m[1] - ey, f.pos_m[0] + ex, f.pos_m[1] + ey)


def _occupancy(spec: RoomSpec, skip: int | None):
    """Returns (blocked floor rects, floor discs, supports, discs per support), leaving object `skip` out."""
    walls = spec.walls()
    blocked = [furniture_rect(spec, i) for i in range(len(spec.furniture))]
    for f in spec.features:
        if f.kind == "door":  # the sampler's ~0.6 m apron in front of doors
            blocked.append(furniture_footprint("storage box", "medium", *walls[f.wall], f.offset_m)[0])
        elif f.kind == "shelf":
            blocked.append(_wall_box(walls[f.wall], f.offset_m, f.depth_m, f.width_m))
    discs = [(*a.pos_m, AVATAR_RADIUS_M + 0.05) for a in spec.avatars.values()]
    supports: list[tuple[str, Rect, float, float]] = []  # (name, area, height, clearance)
    for i, f in enumerate(spec.furniture):
        for area, z, clearance, _ in furniture_surfaces(f):
            supports.append((f"furniture:{i}", area, z, clearance))
    for i, sh in enumerate(spec.shelves):
        rect = _wall_box(walls[sh.wall], sh.offset_m, sh.depth_m, sh.width_m - 0.1, inset=0.04)
        supports.append((f"shelf:{i}", rect, sh.bottom_m, 0.45))
    on: dict[str, list[tuple[float, float, float]]] = {}
    for j, o in enumerate(spec.objects):
        if j == skip:
            continue
        disc = (o.pos_m[0], o.pos_m[1], radius_of(o.type, o.size))
        if o.support == "floor":
            discs.append(disc)
        else:
            on.setdefault(o.support, []).append(disc)
    return blocked, discs, supports, on


def _free(x, y, r, discs) -> bool:
    return all(math.hypot(x - ox, y - oy) >= r + orad + GAP_M for ox, oy, orad in discs)


def draw_placement(
    spec: RoomSpec,
    rng: np.random.Generator,
    type_: str,
    size: str,
    *,
    skip: int | None = None,
    where: Iterable[str] = ("floor", "raised"),
    allowed: Allowed | None = None,
    attempts: int = 100,
) -> tuple[tuple[float, float, float], str] | None:
    """Returns (position, support) for a new object, drawn from `rng`, or None if no try fits.

    `skip` leaves an existing object out (to move it); `allowed(x, y)` can veto positions.
    """
    where = tuple(where)
    blocked, discs, supports, on = _occupancy(spec, skip)
    r = radius_of(type_, size)
    height = get_shape(type_).height_m * SIZE_SCALE[size]
    w, d = spec.size_m
    for _ in range(attempts):
        floor = "floor" in where and ("raised" not in where or rng.random() < FLOOR_SHARE)
        if floor:
            x, y = float(rng.uniform(0, w)), float(rng.uniform(0, d))
            if not floor_contains(spec.size_m, spec.notch_m, x, y, r + 0.05):
                continue
            box = Rect(x - r, y - r, x + r, y + r)
            if any(box.overlaps(b, GAP_M) for b in blocked) or not _free(x, y, r, discs):
                continue
            if allowed is None or allowed(x, y):
                return (x, y, GAP_M / 10), "floor"
            continue
        if "raised" not in where or not supports:
            continue
        name, rect, z, clearance = supports[int(rng.integers(len(supports)))]
        if height > clearance - 0.02 or rect.x1 - rect.x0 < 2 * r or rect.y1 - rect.y0 < 2 * r:
            continue
        x, y = float(rng.uniform(rect.x0 + r, rect.x1 - r)), float(rng.uniform(rect.y0 + r, rect.y1 - r))
        if _free(x, y, r, on.get(name, ())) and (allowed is None or allowed(x, y)):
            return (x, y, z + GAP_M / 10), name
    return None


def add_object(
    spec: RoomSpec,
    rng: np.random.Generator,
    type_: str,
    colour: str,
    size: str | None = None,
    *,
    exclude: Iterable[tuple[str, str]] = HELD_OUT_PAIRS,
    **placement,
) -> RoomSpec | None:
    """Returns the room with one more object (size drawn if None), or None if it does not fit.

    Raises ValueError if (colour, type_) is in `exclude`: draw random colours from
    `sim.sampling.colours_for(type_)`, and pass an `exclude` without the pair to add one on purpose.
    """
    _refuse_excluded("add_object", colour, type_, exclude)
    size = str(rng.choice(SIZES)) if size is None else size
    spot = draw_placement(spec, rng, type_, size, **placement)
    if spot is None:
        return None
    pos, support = spot
    obj = ObjectSpec(type_, colour, size, pos, float(rng.uniform(-math.pi, math.pi)), support)
    return dataclasses.replace(spec, objects=spec.objects + (obj,))


def move_object(spec: RoomSpec, rng: np.random.Generator, index: int, **placement) -> RoomSpec | None:
    """Returns the room with object `index` somewhere else (same index and looks), or None if nowhere fits."""
    o = spec.objects[index]
    spot = draw_placement(spec, rng, o.type, o.size, skip=index, **placement)
    if spot is None:
        return None
    pos, support = spot
    moved = dataclasses.replace(o, pos_m=pos, support=support, yaw_rad=float(rng.uniform(-math.pi, math.pi)))
    return dataclasses.replace(spec, objects=spec.objects[:index] + (moved,) + spec.objects[index + 1 :])


def remove_objects(spec: RoomSpec, indices: Iterable[int]) -> RoomSpec:
    """Returns the room without the given objects (later objects' indices shift down)."""
    gone = set(indices)
    return dataclasses.replace(spec, objects=tuple(o for i, o in enumerate(spec.objects) if i not in gone))


def recolour_object(
    spec: RoomSpec, index: int, colour: str, *, exclude: Iterable[tuple[str, str]] = HELD_OUT_PAIRS
) -> RoomSpec:
    """Returns the room with object `index` in another colour (same place); refuses pairs as `add_object`."""
    _refuse_excluded("recolour_object", colour, spec.objects[index].type, exclude)
    o = dataclasses.replace(spec.objects[index], colour=colour)
    return dataclasses.replace(spec, objects=spec.objects[:index] + (o,) + spec.objects[index + 1 :])


def _refuse_excluded(where: str, colour: str, type_: str, exclude: Iterable[tuple[str, str]]) -> None:
    excluded = checked_pairs(exclude, f"{where} exclude")
    if (colour, type_) in excluded:
        raise ValueError(
            f"{where} colour: {colour!r} {type_} is held out of rooms (exclude={sorted(excluded)}); draw "
            f"colours from sim.sampling.colours_for({type_!r}), or pass an exclude without "
            f"{(colour, type_)!r} to add one on purpose"
        )
