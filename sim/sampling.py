"""Draws a random `RoomSpec` with the paper's randomisation (appendix "Randomisation").

The appendix gives the room's shape and size, the counts of shelves, furniture and small objects, and that
furniture stands against the walls; the rest is ours: the counts of doors (1-2) and windows (0-3), the
sizes and heights of doors, windows and shelves, the clearances, and which surfaces hold the second group
of small objects (the appendix says "on top of furniture items"; here also the insides of containers and
the shelves).

All randomness flows through one `np.random.Generator`, so `sample_room(seed)` is a pure function of the
seed. Placement is by rejection: a room whose items cannot all be placed is redrawn from the same
generator, which keeps the result deterministic. Every footprint is an axis-aligned rectangle (walls are
axis-aligned and furniture stands square to them), so overlap tests are exact.

Colour-object pairs in `HELD_OUT_PAIRS` (the paper's orange duck, appendix "Colour-Object Generalisation")
never appear in a sampled room unless `exclude=()` asks for the unrestricted distribution; the held-out
probes of `sim.tasks.probe_setup` add theirs after sampling.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from sim.catalogue import (
    FURNITURE,
    FURNITURE_SIZE_SCALE,
    OBJECT_COLOURS,
    SIZE_SCALE,
    SIZES,
    SMALL_OBJECTS,
    WALL_COLOURS,
)
from sim.room_spec import (
    AvatarSpec,
    FurnitureSpec,
    ObjectSpec,
    RoomSpec,
    WallFeature,
    floor_contains,
    wall_segments,
)
from sim.shape_registry import get_shape

AVATAR_RADIUS_M = 0.25
"""Radius of an avatar's collision cylinder (shared with `sim.mjcf`)."""
CEILING_HEIGHT_M = 3.0
DOOR_WIDTH_M, DOOR_HEIGHT_M = 0.9, 2.1
SHELF_DEPTH_M, SHELF_THICKNESS_M = 0.3, 0.04
_GAP_M = 0.01  # clearance between things placed next to each other at reset
_MAX_ATTEMPTS = 200

HELD_OUT_PAIRS: tuple[tuple[str, str], ...] = (("orange", "rubber duck"),)
"""(colour, type) pairs kept out of sampled rooms by default: the paper removed every orange duck from the
training data and the environment to probe colour-object generalisation (appendix "Colour-Object
Generalisation"). `exclude=()` restores the unrestricted distribution."""


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle on the floor plan."""

    x0: float
    y0: float
    x1: float
    y1: float

    def overlaps(self, other: Rect, margin: float = 0.0) -> bool:
        """Returns whether the rectangles overlap once this one is inflated by `margin`."""
        return (
            self.x0 - margin < other.x1
            and other.x0 < self.x1 + margin
            and self.y0 - margin < other.y1
            and other.y0 < self.y1 + margin
        )


def sample_room(seed: int, *, exclude: Iterable[tuple[str, str]] = HELD_OUT_PAIRS) -> RoomSpec:
    """Returns the room of a seed: `sample_room_from(np.random.default_rng(seed))` with the seed recorded."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed: {seed!r}; need a non-negative integer")
    return sample_room_from(np.random.default_rng(int(seed)), seed=int(seed), exclude=exclude)


def sample_room_from(
    rng: np.random.Generator,
    seed: int | None = None,
    *,
    exclude: Iterable[tuple[str, str]] = HELD_OUT_PAIRS,
) -> RoomSpec:
    """Returns a random room drawn from `rng`, holding no (colour, type) pair of `exclude`."""
    excluded = checked_pairs(exclude, "sample_room exclude")
    for _ in range(_MAX_ATTEMPTS):
        spec = _try_room(rng, seed, excluded)
        if spec is not None:
            # The colour draws already avoid `excluded`; this guards the promise against a future draw
            # that bypasses `_draw_colour`.
            found = held_out_pairs_in(spec, excluded)
            if found:
                raise RuntimeError(f"sample_room: room of seed {seed} holds excluded pairs {found}")
            return spec
    raise RuntimeError(f"could not place a room in {_MAX_ATTEMPTS} attempts (seed {seed})")


def checked_pairs(pairs: Iterable[tuple[str, str]], where: str) -> frozenset[tuple[str, str]]:
    """Returns `pairs` as a set, after checking each is a (colour, type) the catalogue knows.

    Raises ValueError naming `where` if a pair is malformed or would leave some type with no colour.
    """
    if isinstance(pairs, str | bytes) or not isinstance(pairs, Iterable):
        raise ValueError(f"{where}: {pairs!r}; need (colour, type) pairs, e.g. {HELD_OUT_PAIRS}, or ()")
    out = set()
    for pair in pairs:
        if not isinstance(pair, tuple) or len(pair) != 2:
            raise ValueError(f"{where}: {pair!r} is not a (colour, type) pair, e.g. {HELD_OUT_PAIRS[0]}")
        colour, type_ = pair
        if colour not in OBJECT_COLOURS:
            raise ValueError(f"{where}: colour {colour!r} of {pair!r}; allowed: {list(OBJECT_COLOURS)}")
        if type_ not in SMALL_OBJECTS and type_ not in FURNITURE:
            raise ValueError(
                f"{where}: type {type_!r} of {pair!r}; allowed: {list(SMALL_OBJECTS) + list(FURNITURE)}"
            )
        out.add((colour, type_))
    for type_ in {t for _, t in out}:
        if all((c, type_) in out for c in OBJECT_COLOURS):
            raise ValueError(f"{where}: excludes every colour of {type_!r}; leave at least one out")
    return frozenset(out)


def colours_for(type_: str, exclude: Iterable[tuple[str, str]] = HELD_OUT_PAIRS) -> tuple[str, ...]:
    """Returns the colours an object or furniture `type_` may take in a room, in catalogue order."""
    excluded = checked_pairs(exclude, "colours_for exclude")
    return tuple(c for c in OBJECT_COLOURS if (c, type_) not in excluded)


def held_out_pairs_in(
    room: RoomSpec, pairs: Iterable[tuple[str, str]] = HELD_OUT_PAIRS
) -> tuple[tuple[str, str], ...]:
    """Returns the (colour, type) pairs of `pairs` that some object or furniture item of `room` has, sorted."""
    wanted = checked_pairs(pairs, "held_out_pairs_in pairs")
    present = {(e.colour, e.type) for e in room.objects + room.furniture}
    return tuple(sorted(present & wanted))


def _draw_colour(rng: np.random.Generator, type_: str, excluded: frozenset[tuple[str, str]]) -> str:
    colour = str(rng.choice(OBJECT_COLOURS))
    if (colour, type_) in excluded:
        # Redraw once, with the same generator, from the colours left to this type: the room stays a pure
        # function of the generator, and each remaining colour of the type stays equally likely (1/9 for
        # the duck). The extra draw happens only here, so a seed whose attempts never drew an excluded
        # pair gets the room `exclude=()` gives; one that did (also in an attempt placement rejected, so
        # about 15% of seeds for the duck) gets another room from there on.
        left = [c for c in OBJECT_COLOURS if (c, type_) not in excluded]
        colour = left[int(rng.integers(len(left)))]
    return colour


def furniture_footprint(
    type_: str, size: str, wall_start, wall_end, offset_m: float
) -> tuple[Rect, tuple, float]:
    """Returns (footprint, centre, yaw) of furniture standing against a wall at `offset_m` along it."""
    shape = get_shape(type_)
    scale = FURNITURE_SIZE_SCALE[size]
    hx, hy = shape.half_extents[0] * scale, shape.half_extents[1] * scale
    (ax, ay), (bx, by) = wall_start, wall_end
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    nx, ny = -uy, ux  # interior normal
    cx = ax + ux * offset_m + nx * (hx + _GAP_M)
    cy = ay + uy * offset_m + ny * (hx + _GAP_M)
    # Along the wall the footprint spans hy, into the room hx.
    ex = abs(ux) * hy + abs(nx) * hx
    ey = abs(uy) * hy + abs(ny) * hx
    return Rect(cx - ex, cy - ey, cx + ex, cy + ey), (cx, cy), math.atan2(ny, nx)


def furniture_surfaces(item: FurnitureSpec) -> list[tuple[Rect, float, float, bool]]:
    """Returns each resting area of a furniture item in the world: (area, height, clearance, container)."""
    shape, scale = get_shape(item.type), FURNITURE_SIZE_SCALE[item.size]
    c, s = math.cos(item.yaw_rad), math.sin(item.yaw_rad)
    out = []
    for surf in shape.surfaces:
        sx, sy = surf.center_xy[0] * scale, surf.center_xy[1] * scale
        cx, cy = item.pos_m[0] + c * sx - s * sy, item.pos_m[1] + s * sx + c * sy
        hx, hy = surf.half_xy[0] * scale, surf.half_xy[1] * scale
        ex, ey = abs(c) * hx + abs(s) * hy, abs(s) * hx + abs(c) * hy
        area = Rect(cx - ex, cy - ey, cx + ex, cy + ey)
        out.append((area, surf.z_m * scale, surf.clearance_m * scale, surf.container))
    return out


def _try_room(
    rng: np.random.Generator, seed: int | None, excluded: frozenset[tuple[str, str]]
) -> RoomSpec | None:
    w, d = (float(v) for v in rng.uniform(6.0, 10.0, size=2))
    # The outer walls W and D must stay the two longest: W >= D - nd and D >= W - nw.
    notch = (float(rng.uniform(max(1.5, w - d), w - 4.0)), float(rng.uniform(max(1.5, d - w), d - 4.0)))
    walls = wall_segments((w, d), notch)
    lengths = [math.dist(a, b) for a, b in walls]
    wall_colour, ceiling_colour = (str(c) for c in rng.choice(WALL_COLOURS, size=2))

    features: list[WallFeature] = []
    # Per wall, the occupied intervals along it: floor-level (furniture, doors) and wall-level.
    floor_use: list[list[tuple[float, float, float]]] = [[] for _ in walls]  # (lo, hi, top height)
    wall_use: list[list[tuple[float, float, float, float]]] = [[] for _ in walls]  # (lo, hi, z0, z1)
    keep_out: list[Rect] = []  # floor in front of doors stays clear

    def free_on_wall(wall: int, lo: float, hi: float, z0: float, z1: float) -> bool:
        if lo < 0.15 or hi > lengths[wall] - 0.15:
            return False
        for a, b, top in floor_use[wall]:
            if lo < b and a < hi and z0 < top + 0.35:
                return False
        return all(not (lo < b and a < hi and z0 < c1 and c0 < z1) for a, b, c0, c1 in wall_use[wall])

    for _ in range(int(rng.integers(1, 3))):  # doors: 1-2
        wall = int(rng.integers(6))
        if lengths[wall] < DOOR_WIDTH_M + 0.6:
            continue
        off = float(rng.uniform(DOOR_WIDTH_M / 2 + 0.3, lengths[wall] - DOOR_WIDTH_M / 2 - 0.3))
        lo, hi = off - DOOR_WIDTH_M / 2, off + DOOR_WIDTH_M / 2
        if not free_on_wall(wall, lo, hi, 0.0, DOOR_HEIGHT_M):
            continue
        features.append(WallFeature("door", wall, off, DOOR_WIDTH_M, 0.0, DOOR_HEIGHT_M))
        wall_use[wall].append((lo, hi, 0.0, DOOR_HEIGHT_M))
        floor_use[wall].append((lo, hi, DOOR_HEIGHT_M))
        keep_out.append(furniture_footprint("storage box", "medium", *walls[wall], off)[0])  # ~0.6 m apron

    furniture: list[FurnitureSpec] = []
    rects: list[Rect] = []
    for _ in range(int(rng.integers(2, 5))):  # furniture: 2-4 (paper)
        type_ = str(rng.choice(FURNITURE))
        size = str(rng.choice(SIZES))
        colour = _draw_colour(rng, type_, excluded)
        shape = get_shape(type_)
        half_along = shape.half_extents[1] * FURNITURE_SIZE_SCALE[size]
        height = shape.height_m * FURNITURE_SIZE_SCALE[size]
        for _attempt in range(20):
            wall = int(rng.integers(6))
            if lengths[wall] < 2 * half_along + 0.4:
                continue
            off = float(rng.uniform(half_along + 0.2, lengths[wall] - half_along - 0.2))
            rect, centre, yaw = furniture_footprint(type_, size, *walls[wall], off)
            if not _rect_inside((w, d), notch, rect):
                continue
            if any(rect.overlaps(r, 0.05) for r in rects + keep_out):
                continue
            if not free_on_wall(wall, off - half_along, off + half_along, 0.0, height):
                continue
            furniture.append(
                FurnitureSpec(type_, colour, size, wall, (float(centre[0]), float(centre[1])), float(yaw))
            )
            rects.append(rect)
            floor_use[wall].append((off - half_along, off + half_along, height))
            break
        else:
            return None
    if len(furniture) < 2:
        return None

    for _ in range(int(rng.integers(0, 4))):  # windows: 0-3
        wall = int(rng.integers(6))
        width, bottom = float(rng.uniform(0.8, 1.6)), float(rng.uniform(0.9, 1.3))
        height = float(rng.uniform(0.8, 1.2))
        if lengths[wall] < width + 0.5:
            continue
        off = float(rng.uniform(width / 2 + 0.25, lengths[wall] - width / 2 - 0.25))
        if free_on_wall(wall, off - width / 2, off + width / 2, bottom, bottom + height):
            features.append(WallFeature("window", wall, off, width, bottom, height))
            wall_use[wall].append((off - width / 2, off + width / 2, bottom, bottom + height))

    shelf_boxes: list[tuple[Rect, float, float]] = []
    shelf_count = int(rng.integers(0, 9))  # shelves on walls: 0-8 (paper); their widths and heights are ours
    for _ in range(shelf_count):
        for _attempt in range(20):
            wall = int(rng.integers(6))
            width, top = float(rng.uniform(0.8, 1.4)), float(rng.uniform(0.6, 1.8))
            if lengths[wall] < width + 0.5:
                continue
            off = float(rng.uniform(width / 2 + 0.25, lengths[wall] - width / 2 - 0.25))
            z0, z1 = top - SHELF_THICKNESS_M, top + 0.45  # room above the board for objects
            if not free_on_wall(wall, off - width / 2, off + width / 2, z0, z1):
                continue
            # Shelves stick out over the floor: keep them clear of furniture (also on the adjacent wall at
            # a corner) and of other shelves at the same height.
            rect = _wall_box(walls[wall], off, SHELF_DEPTH_M, width)[0]
            if any(rect.overlaps(r, _GAP_M) for r in rects):
                continue
            if any(rect.overlaps(r, _GAP_M) and z0 < b1 and b0 < z1 for r, b0, b1 in shelf_boxes):
                continue
            shelf_boxes.append((rect, z0, z1))
            features.append(WallFeature("shelf", wall, off, width, top, SHELF_THICKNESS_M, SHELF_DEPTH_M))
            wall_use[wall].append((off - width / 2, off + width / 2, z0, z1))
            break
        else:
            return None
    shelves = [f for f in features if f.kind == "shelf"]

    objects: list[ObjectSpec] = []
    discs: list[tuple[float, float, float]] = []  # (x, y, radius) of floor objects

    def draw_looks() -> tuple[str, str, str]:
        type_ = str(rng.choice(SMALL_OBJECTS))
        return type_, _draw_colour(rng, type_, excluded), str(rng.choice(SIZES))

    for _ in range(int(rng.integers(2, 7))):  # on the floor: 2-6 (paper)
        type_, colour, size = draw_looks()
        radius = _radius(type_, size)
        for _attempt in range(50):
            x, y = float(rng.uniform(0, w)), float(rng.uniform(0, d))
            if not _free_floor((w, d), notch, x, y, radius, rects + keep_out, discs):
                continue
            yaw = float(rng.uniform(-math.pi, math.pi))
            objects.append(ObjectSpec(type_, colour, size, (x, y, _GAP_M / 10), yaw, "floor"))
            discs.append((x, y, radius))
            break
        else:
            return None

    # Supports: furniture surfaces and shelves, as world rectangles with a height.
    supports: list[tuple[str, Rect, float, float]] = []  # (name, area, height, clearance)
    for i, f in enumerate(furniture):
        for area, z, clearance, _ in furniture_surfaces(f):
            supports.append((f"furniture:{i}", area, z, clearance))
    for i, sh in enumerate(shelves):
        rect, _, _ = _wall_box(walls[sh.wall], sh.offset_m, sh.depth_m, sh.width_m - 0.1, inset=0.04)
        supports.append((f"shelf:{i}", rect, sh.bottom_m, 0.45))
    if not supports:
        return None
    placed_on: dict[str, list[tuple[float, float, float]]] = {}
    # 2-6: the paper's count of objects "on top of furniture items"; also using container insides and the
    # shelves as supports is ours.
    for _ in range(int(rng.integers(2, 7))):
        type_, colour, size = draw_looks()
        radius = _radius(type_, size)
        for _attempt in range(50):
            name, rect, z, clearance = supports[int(rng.integers(len(supports)))]
            too_tall = get_shape(type_).height_m * SIZE_SCALE[size] > clearance - 0.02
            if too_tall or rect.x1 - rect.x0 < 2 * radius or rect.y1 - rect.y0 < 2 * radius:
                continue
            x = float(rng.uniform(rect.x0 + radius, rect.x1 - radius))
            y = float(rng.uniform(rect.y0 + radius, rect.y1 - radius))
            others = placed_on.setdefault(name, [])
            if any(math.hypot(x - ox, y - oy) < radius + r + _GAP_M for ox, oy, r in others):
                continue
            yaw = float(rng.uniform(-math.pi, math.pi))
            objects.append(ObjectSpec(type_, colour, size, (x, y, z + _GAP_M / 10), yaw, name))
            others.append((x, y, radius))
            break
        else:
            return None

    avatars = {}
    shelf_rects = [_wall_box(walls[s.wall], s.offset_m, s.depth_m, s.width_m)[0] for s in shelves]
    for role in ("setter", "solver"):
        for _attempt in range(100):
            x, y = float(rng.uniform(0, w)), float(rng.uniform(0, d))
            blocked = rects + shelf_rects
            if not _free_floor((w, d), notch, x, y, AVATAR_RADIUS_M + 0.05, blocked, discs):
                continue
            avatars[role] = AvatarSpec((x, y), float(rng.uniform(-math.pi, math.pi)))
            discs.append((x, y, AVATAR_RADIUS_M))
            break
        else:
            return None

    return RoomSpec(
        seed=seed,
        size_m=(w, d),
        notch_m=notch,
        height_m=CEILING_HEIGHT_M,
        wall_colour=wall_colour,
        ceiling_colour=ceiling_colour,
        features=tuple(features),
        furniture=tuple(furniture),
        objects=tuple(objects),
        avatars=avatars,
    )


def _radius(type_: str, size: str) -> float:
    half = get_shape(type_).half_extents
    return float(math.hypot(half[0], half[1]) * SIZE_SCALE[size])


def _wall_box(wall, offset_m: float, depth_m: float, width_m: float = 0.0, inset: float = 0.0):
    """Returns (rect, centre, yaw) of a `width_m` x `depth_m` box flush against a wall."""
    (ax, ay), (bx, by) = wall
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    nx, ny = -uy, ux
    cx = ax + ux * offset_m + nx * depth_m / 2
    cy = ay + uy * offset_m + ny * depth_m / 2
    ex = abs(ux) * width_m / 2 + abs(nx) * (depth_m / 2 - inset)
    ey = abs(uy) * width_m / 2 + abs(ny) * (depth_m / 2 - inset)
    return Rect(cx - ex, cy - ey, cx + ex, cy + ey), (cx, cy), math.atan2(ny, nx)


def _rect_inside(size_m, notch_m, rect: Rect) -> bool:
    w, d = size_m
    nw, nd = notch_m
    if rect.x0 < 0 or rect.y0 < 0 or rect.x1 > w or rect.y1 > d:
        return False
    return not rect.overlaps(Rect(w - nw, d - nd, w, d))


def _free_floor(size_m, notch_m, x, y, radius, rects, discs) -> bool:
    if not floor_contains(size_m, notch_m, x, y, radius + 0.05):
        return False
    disc = Rect(x - radius, y - radius, x + radius, y + radius)
    if any(disc.overlaps(r, _GAP_M) for r in rects):
        return False
    return all(math.hypot(x - ox, y - oy) >= radius + r + _GAP_M for ox, oy, r in discs)
