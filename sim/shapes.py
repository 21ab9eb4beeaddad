"""What a catalogue type is made of: coloured visual meshes, collision primitives and support surfaces.

Conventions (every shape, at size "medium", before the size scale is applied):
- metres; z up; the origin is the centre of the footprint on the resting plane (the lowest point is z=0);
- a shape's front faces +x (a car drives towards +x; a chair's seat opens towards +x);
- visual parts are `Part`s: one merged mesh per colour, the colour being "main" (the object's sampled
  colour) or a key of `sim.catalogue.DETAIL_RGB`;
- collision is a handful of MuJoCo primitives (`Collider`); they are never drawn in agent views.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sim.meshes import Mesh, rotation

COLLIDER_TYPES = ("box", "sphere", "capsule", "cylinder", "ellipsoid")


@dataclass(frozen=True, eq=False)
class Part:
    """One visual mesh drawn in one colour."""

    mesh: Mesh
    """Geometry in the shape's frame."""
    colour: str = "main"
    """"main" for the sampled object colour, else a key of `DETAIL_RGB` ("dark", "light", "wood", ...)."""


@dataclass(frozen=True)
class Collider:
    """A MuJoCo collision primitive, with MuJoCo's `size` semantics for its type."""

    type: str
    """One of COLLIDER_TYPES."""
    size: tuple[float, ...]
    """box: half extents (3); sphere: (r,); capsule/cylinder: (r, half-length); ellipsoid: radii (3)."""
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Centre in the shape's frame."""
    euler_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Orientation (intrinsic x-y-z, degrees); capsules and cylinders run along their local z."""

    def __post_init__(self) -> None:
        if self.type not in COLLIDER_TYPES:
            raise ValueError(f"Collider.type: {self.type!r}; allowed: {COLLIDER_TYPES}")
        need = {"box": 3, "sphere": 1, "capsule": 2, "cylinder": 2, "ellipsoid": 3}[self.type]
        if len(self.size) != need or min(self.size) <= 0:
            raise ValueError(f"Collider.size for {self.type}: {self.size}; need {need} positive numbers")

    def corners(self) -> np.ndarray:
        """Returns the 8 corners of this primitive's bounding box in the shape's frame, (8, 3)."""
        if self.type in ("box", "ellipsoid"):
            half = np.array(self.size)
        elif self.type == "sphere":
            half = np.full(3, self.size[0])
        elif self.type == "capsule":
            half = np.array([self.size[0], self.size[0], self.size[0] + self.size[1]])
        else:
            half = np.array([self.size[0], self.size[0], self.size[1]])
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return (signs * half) @ rotation(self.euler_deg).T + np.array(self.pos)


@dataclass(frozen=True)
class Surface:
    """A horizontal rectangle where small objects may be placed at reset (a table top, a box floor)."""

    center_xy: tuple[float, float]
    """Centre in the shape's frame."""
    half_xy: tuple[float, float]
    """Half extents of the usable area (already inset from edges and walls)."""
    z_m: float
    """Height of the surface above the shape's resting plane."""
    container: bool = False
    """True for the floor of an open container (storage box, chest)."""
    clearance_m: float = 1.0
    """Free height above the surface (below the next board of a bookcase, say); taller objects go elsewhere."""


@dataclass(frozen=True, eq=False)
class Shape:
    """A catalogue type: what it looks like, how it collides and what it can carry."""

    name: str
    """The catalogue name ("rubber duck", "dining table")."""
    parts: tuple[Part, ...]
    """Visual meshes; at least one takes the "main" colour."""
    colliders: tuple[Collider, ...]
    """Collision primitives; together they should cover the visual silhouette."""
    surfaces: tuple[Surface, ...] = ()
    """Where small objects may start (furniture only)."""
    mass_kg: float = 0.5
    """Total mass of a small object at medium size (furniture is static and ignores it)."""
    half_extents: np.ndarray = field(init=False)
    """(3,) half extents of the bounding box of parts and colliders in x and y; full height in z."""

    def __post_init__(self) -> None:
        if not any(p.colour == "main" for p in self.parts):
            raise ValueError(f"Shape {self.name!r}: one part must take the 'main' colour")
        if not self.colliders:
            raise ValueError(f"Shape {self.name!r}: needs at least one collider")
        points = np.concatenate([p.mesh.vertices for p in self.parts] + [c.corners() for c in self.colliders])
        lo, hi = points.min(axis=0), points.max(axis=0)
        if abs(lo[2]) > 0.02:
            raise ValueError(f"Shape {self.name!r}: lowest point is z={lo[2]:.3f}; it must rest on z=0")
        half = np.array([max(-lo[0], hi[0]), max(-lo[1], hi[1]), hi[2]])
        object.__setattr__(self, "half_extents", half)

    @property
    def height_m(self) -> float:
        """Returns the height at medium size."""
        return float(self.half_extents[2])


Builder = Callable[[], Shape]
"""A zero-argument function that returns one catalogue type's shape at medium size."""


def shape_registrar(builders: dict[str, Builder]) -> Callable[[str], Callable[[Builder], Builder]]:
    """Returns the `@shape(name)` decorator that files a definitions module's builders into `builders`.

    `sim.shape_registry` gathers the builders of `sim.furniture` and `sim.objects`; this module knows
    neither, so the definitions can import it without a cycle.
    """

    def shape(name: str) -> Callable[[Builder], Builder]:
        def register(builder: Builder) -> Builder:
            if name in builders:
                raise ValueError(f"shape {name!r} registered twice")
            builders[name] = builder
            return builder

        return register

    return shape
