"""`RoomSpec`: everything needed to rebuild one Playroom room exactly, and its JSON form.

A spec is plain data (no MuJoCo): the L-shaped floor plan, colours, wall features (doors, windows,
shelves), furniture, small objects and the two avatars' start poses. `sim.sampling` draws one from a
seed; `sim.mjcf` turns one into a MuJoCo model. JSON round trips are exact (floats are written with
`repr`, which Python reads back bit for bit), so a recorded episode's room can be rebuilt and re-rendered
bit for bit.

Floor plan: the bounding rectangle [0, W] x [0, D] minus a notch [W - nw, W] x [D - nd, D]. Walls run
counter-clockwise with the interior on their left:
  0: (0,0)->(W,0)   1: (W,0)->(W,D-nd)   2: (W,D-nd)->(W-nw,D-nd)   3: (W-nw,D-nd)->(W-nw,D)
  4: (W-nw,D)->(0,D)   5: (0,D)->(0,0)
"""

from __future__ import annotations

import json
import math
from dataclasses import MISSING, asdict, dataclass, fields

from sim.catalogue import FURNITURE, OBJECT_COLOURS, SIZES, SMALL_OBJECTS, WALL_COLOURS

ROOM_SPEC_VERSION = 1
WALL_FEATURES = ("door", "window", "shelf")
ROLES = ("setter", "solver")


@dataclass(frozen=True)
class WallFeature:
    """A door, a window or a shelf on a wall."""

    kind: str
    """One of WALL_FEATURES."""
    wall: int
    """Index of the wall (0-5, see the module docstring)."""
    offset_m: float
    """Distance of the feature's centre from the wall's start point."""
    width_m: float
    """Extent along the wall."""
    bottom_m: float
    """Height of the feature's lower edge above the floor (0 for doors; the shelf board's top for shelves)."""
    height_m: float
    """Vertical extent (a shelf's board thickness)."""
    depth_m: float = 0.0
    """How far a shelf sticks out into the room (0 for doors and windows)."""


@dataclass(frozen=True)
class FurnitureSpec:
    """A furniture item standing with its back against a wall."""

    type: str
    """One of `sim.catalogue.FURNITURE`."""
    colour: str
    """One of `sim.catalogue.OBJECT_COLOURS`."""
    size: str
    """One of `sim.catalogue.SIZES`."""
    wall: int
    """The wall it stands against."""
    pos_m: tuple[float, float]
    """Centre of its footprint on the floor (x, y)."""
    yaw_rad: float
    """Heading of its front (+x in the shape frame) in the world."""


@dataclass(frozen=True)
class ObjectSpec:
    """A small object's type, looks and initial pose."""

    type: str
    """One of `sim.catalogue.SMALL_OBJECTS`."""
    colour: str
    """One of `sim.catalogue.OBJECT_COLOURS`."""
    size: str
    """One of `sim.catalogue.SIZES`."""
    pos_m: tuple[float, float, float]
    """Position of the shape origin (centre of its base) in the world."""
    yaw_rad: float
    """Heading about the vertical axis."""
    support: str
    """What it starts on: "floor", "furniture:<i>" or "shelf:<i>" (indices into the spec's lists)."""


@dataclass(frozen=True)
class AvatarSpec:
    """An avatar's start pose."""

    pos_m: tuple[float, float]
    """Position of the base centre on the floor (x, y)."""
    yaw_rad: float
    """Heading; 0 looks along +x."""


@dataclass(frozen=True)
class RoomSpec:
    """One Playroom room, complete enough to rebuild exactly."""

    seed: int | None
    """The seed it was sampled from (None for hand-built rooms)."""
    size_m: tuple[float, float]
    """(W, D): the two longest walls, each 6-10 m (paper appendix "Randomisation")."""
    notch_m: tuple[float, float]
    """(nw, nd): the corner cut out of the rectangle; W - nw and D - nd are at least 4 m."""
    height_m: float
    """Ceiling height."""
    wall_colour: str
    """One of `sim.catalogue.WALL_COLOURS`."""
    ceiling_colour: str
    """One of `sim.catalogue.WALL_COLOURS`."""
    features: tuple[WallFeature, ...]
    """Doors, windows and shelves."""
    furniture: tuple[FurnitureSpec, ...]
    """2-4 items against walls."""
    objects: tuple[ObjectSpec, ...]
    """Small objects, on the floor and on furniture or shelves."""
    avatars: dict[str, AvatarSpec]
    """Start poses keyed by role ("setter", "solver")."""
    version: int = ROOM_SPEC_VERSION
    """Format version of this spec."""

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def shelves(self) -> tuple[WallFeature, ...]:
        """Returns the shelf features in spec order (the indices "shelf:<i>" refers to)."""
        return tuple(f for f in self.features if f.kind == "shelf")

    def walls(self) -> tuple[tuple[tuple[float, float], tuple[float, float]], ...]:
        """Returns the six walls as (start, end) points, counter-clockwise."""
        return wall_segments(self.size_m, self.notch_m)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Returns whether (x, y) is inside the floor plan, at least `margin` from every wall."""
        return floor_contains(self.size_m, self.notch_m, x, y, margin)

    def to_json(self) -> str:
        """Returns the spec as a JSON string that `from_json` reads back exactly."""
        return json.dumps(asdict(self), sort_keys=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str | bytes) -> RoomSpec:
        """Returns the spec a JSON string describes; a bad field raises ValueError naming it."""
        try:
            raw = json.loads(text)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"RoomSpec JSON is not valid JSON: {exc}") from exc
        if not isinstance(raw, dict):
            raise ValueError("RoomSpec JSON must be an object")
        version = raw.get("version")
        if version != ROOM_SPEC_VERSION:
            raise ValueError(f"RoomSpec.version: {version!r}; this build reads version {ROOM_SPEC_VERSION}")
        try:
            return cls(
                seed=_get(raw, "seed", (int, type(None))),
                size_m=_pair(raw, "size_m"),
                notch_m=_pair(raw, "notch_m"),
                height_m=float(_get(raw, "height_m", (int, float))),
                wall_colour=_get(raw, "wall_colour", str),
                ceiling_colour=_get(raw, "ceiling_colour", str),
                features=tuple(
                    _record(WallFeature, f, f"features[{i}]") for i, f in enumerate(_list(raw, "features"))
                ),
                furniture=tuple(
                    _record(FurnitureSpec, f, f"furniture[{i}]")
                    for i, f in enumerate(_list(raw, "furniture"))
                ),
                objects=tuple(
                    _record(ObjectSpec, o, f"objects[{i}]") for i, o in enumerate(_list(raw, "objects"))
                ),
                avatars={
                    role: _record(AvatarSpec, a, f"avatars.{role}")
                    for role, a in _get(raw, "avatars", dict).items()
                },
                version=version,
            )
        except TypeError as exc:
            raise ValueError(f"RoomSpec JSON: {exc}") from exc


def feature_centre(spec: RoomSpec, feature: WallFeature) -> tuple[float, float, float]:
    """Returns the centre of a door, window (on the wall surface) or shelf board (its middle)."""
    (ax, ay), (bx, by) = spec.walls()[feature.wall]
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    nx, ny = -uy, ux  # interior normal
    out = feature.depth_m / 2
    z = (
        feature.bottom_m - feature.height_m / 2
        if feature.kind == "shelf"
        else feature.bottom_m + feature.height_m / 2
    )
    return (ax + ux * feature.offset_m + nx * out, ay + uy * feature.offset_m + ny * out, z)


def wall_segments(size_m, notch_m) -> tuple[tuple[tuple[float, float], tuple[float, float]], ...]:
    """Returns the six walls of an L-shaped floor plan as (start, end) points, counter-clockwise."""
    w, d = size_m
    nw, nd = notch_m
    corners = [(0.0, 0.0), (w, 0.0), (w, d - nd), (w - nw, d - nd), (w - nw, d), (0.0, d)]
    return tuple((corners[i], corners[(i + 1) % 6]) for i in range(6))


def floor_contains(size_m, notch_m, x: float, y: float, margin: float = 0.0) -> bool:
    """Returns whether (x, y) lies in the L-shaped floor plan, at least `margin` from its walls."""
    w, d = size_m
    nw, nd = notch_m
    if not (margin <= x <= w - margin and margin <= y <= d - margin):
        return False
    # Outside the notch, inflated by the margin.
    return not (x > w - nw - margin and y > d - nd - margin)


def _validate(spec: RoomSpec) -> None:
    w, d = spec.size_m
    nw, nd = spec.notch_m
    for name, value in (("size_m", spec.size_m), ("notch_m", spec.notch_m)):
        if len(value) != 2 or not all(isinstance(v, float | int) and math.isfinite(v) for v in value):
            raise ValueError(f"RoomSpec.{name}: {value!r}; need two finite numbers in metres")
    if not (6.0 <= w <= 10.0 and 6.0 <= d <= 10.0):
        raise ValueError(f"RoomSpec.size_m: {spec.size_m}; both walls must be 6-10 m")
    if not (0.0 < nw <= w - 4.0 and 0.0 < nd <= d - 4.0):
        raise ValueError(f"RoomSpec.notch_m: {spec.notch_m}; need 0 < notch and W-nw, D-nd >= 4 m")
    if w - nw > d or d - nd > w:
        raise ValueError(
            f"RoomSpec.notch_m: {spec.notch_m}; the outer walls must stay the longest (W-nw <= D, D-nd <= W)"
        )
    if not (2.0 <= spec.height_m <= 5.0):
        raise ValueError(f"RoomSpec.height_m: {spec.height_m}; allowed 2-5 m")
    for name in ("wall_colour", "ceiling_colour"):
        if getattr(spec, name) not in WALL_COLOURS:
            raise ValueError(f"RoomSpec.{name}: {getattr(spec, name)!r}; allowed: {WALL_COLOURS}")
    lengths = [math.dist(a, b) for a, b in spec.walls()]
    for i, f in enumerate(spec.features):
        where = f"RoomSpec.features[{i}]"
        if f.kind not in WALL_FEATURES:
            raise ValueError(f"{where}.kind: {f.kind!r}; allowed: {WALL_FEATURES}")
        if f.wall not in range(6):
            raise ValueError(f"{where}.wall: {f.wall!r}; allowed 0-5")
        if not (0 <= f.offset_m - f.width_m / 2 and f.offset_m + f.width_m / 2 <= lengths[f.wall] + 1e-9):
            raise ValueError(f"{where}: extends past wall {f.wall} (length {lengths[f.wall]:.3f} m)")
    n_shelves = len(spec.shelves)
    for i, f in enumerate(spec.furniture):
        where = f"RoomSpec.furniture[{i}]"
        _check_looks(where, f.type, FURNITURE, f.colour, f.size)
        if not spec.contains(*f.pos_m):
            raise ValueError(f"{where}.pos_m: {f.pos_m} is outside the room")
    for i, o in enumerate(spec.objects):
        where = f"RoomSpec.objects[{i}]"
        _check_looks(where, o.type, SMALL_OBJECTS, o.colour, o.size)
        if len(o.pos_m) != 3 or not all(math.isfinite(v) for v in o.pos_m) or not spec.contains(*o.pos_m[:2]):
            raise ValueError(f"{where}.pos_m: {o.pos_m} must be three finite numbers inside the room")
        kind, _, index = o.support.partition(":")
        limit = {"floor": None, "furniture": len(spec.furniture), "shelf": n_shelves}.get(kind, -1)
        if (
            limit == -1
            or (limit is None) != (index == "")
            or (limit is not None and not _index_ok(index, limit))
        ):
            raise ValueError(f"{where}.support: {o.support!r}; allowed 'floor', 'furniture:<i>', 'shelf:<i>'")
    if sorted(spec.avatars) != sorted(ROLES):
        raise ValueError(f"RoomSpec.avatars: roles {sorted(spec.avatars)}; need exactly {list(ROLES)}")
    for role, a in spec.avatars.items():
        if not (len(a.pos_m) == 2 and spec.contains(*a.pos_m) and math.isfinite(a.yaw_rad)):
            raise ValueError(f"RoomSpec.avatars.{role}: {a} must be a finite pose inside the room")


def _check_looks(where: str, type_: str, types, colour: str, size: str) -> None:
    if type_ not in types:
        raise ValueError(f"{where}.type: {type_!r}; allowed: {list(types)}")
    if colour not in OBJECT_COLOURS:
        raise ValueError(f"{where}.colour: {colour!r}; allowed: {list(OBJECT_COLOURS)}")
    if size not in SIZES:
        raise ValueError(f"{where}.size: {size!r}; allowed: {list(SIZES)}")


def _index_ok(text: str, limit: int) -> bool:
    return text.isdigit() and int(text) < limit


def _get(raw: dict, key: str, types):
    if key not in raw:
        raise ValueError(f"RoomSpec JSON: missing field {key!r}")
    value = raw[key]
    if isinstance(value, bool) or not isinstance(value, types):
        raise ValueError(f"RoomSpec JSON: field {key!r} has type {type(value).__name__}")
    return value


def _list(raw: dict, key: str) -> list:
    return _get(raw, key, list)


def _pair(raw: dict, key: str) -> tuple[float, float]:
    value = _list(raw, key)
    if len(value) != 2 or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        raise ValueError(f"RoomSpec JSON: field {key!r} must be two numbers, got {value!r}")
    return (float(value[0]), float(value[1]))


def _record(cls, raw, where: str):
    if not isinstance(raw, dict):
        raise ValueError(f"RoomSpec JSON: {where} must be an object")
    names = {f.name for f in fields(cls)}
    required = {f.name for f in fields(cls) if f.default is MISSING}
    unknown = set(raw) - names
    if unknown:
        raise ValueError(
            f"RoomSpec JSON: {where} has unknown fields {sorted(unknown)}; allowed {sorted(names)}"
        )
    missing = required - set(raw)
    if missing:
        raise ValueError(f"RoomSpec JSON: {where} is missing {sorted(missing)}")
    values = {}
    for f in fields(cls):
        if f.name not in raw:
            continue
        value = raw[f.name]
        if f.type in ("float", "int"):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"RoomSpec JSON: {where}.{f.name} must be a number, got {value!r}")
            value = int(value) if f.type == "int" else float(value)
        elif isinstance(value, list):
            if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
                raise ValueError(f"RoomSpec JSON: {where}.{f.name} must be numbers, got {value!r}")
            value = tuple(float(v) for v in value)
        elif f.type == "str" and not isinstance(value, str):
            raise ValueError(f"RoomSpec JSON: {where}.{f.name} must be a string, got {value!r}")
        values[f.name] = value
    return cls(**values)
