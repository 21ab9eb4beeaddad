"""Low-poly procedural meshes: the visual geometry of every catalogue type.

The software rasterizer these machines render with pays per vertex, and MuJoCo's own cylinders and
capsules are tessellated far finer than a 96x72 camera can show (a 12-slice cylinder costs ~8x a box).
So every visual part is a merged mesh of a few flat-shaded primitives: one draw call per colour per
object, a few dozen triangles each. Collision uses separate MuJoCo primitives (see `sim.shapes`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh in metres, in the local frame of the shape that owns it."""

    vertices: np.ndarray
    """(V, 3) float64 positions."""
    faces: np.ndarray
    """(F, 3) int32 vertex indices, counter-clockwise seen from outside."""

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Returns the (min, max) corners of the axis-aligned bounding box."""
        return self.vertices.min(axis=0), self.vertices.max(axis=0)


def rotation(euler_deg: tuple[float, float, float]) -> np.ndarray:
    """Returns the 3x3 rotation for intrinsic x-y-z Euler angles in degrees (MuJoCo's default `eulerseq`)."""
    ax, ay, az = (math.radians(a) for a in euler_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return rx @ ry @ rz


def pointing_euler_deg(direction) -> tuple[float, float, float]:
    """Returns intrinsic x-y-z Euler angles in degrees that turn local +z onto `direction`."""
    dx, dy, dz = np.asarray(direction, dtype=np.float64) / np.linalg.norm(direction)
    return (math.degrees(math.atan2(-dy, dz)), math.degrees(math.asin(max(-1.0, min(1.0, dx)))), 0.0)


class MeshBuilder:
    """Accumulates flat-shaded primitives into one mesh; every method returns `self` for chaining."""

    def __init__(self) -> None:
        self._vertices: list[np.ndarray] = []
        self._faces: list[np.ndarray] = []
        self._count = 0

    def _add(self, vertices: np.ndarray, faces: np.ndarray, pos, euler_deg) -> MeshBuilder:
        placed = vertices @ rotation(euler_deg).T + np.asarray(pos, dtype=np.float64)
        self._vertices.append(placed)
        self._faces.append(np.asarray(faces, dtype=np.int32) + self._count)
        self._count += len(vertices)
        return self

    def box(self, half_xyz, pos=(0.0, 0.0, 0.0), euler_deg=(0.0, 0.0, 0.0)) -> MeshBuilder:
        """Adds a box with the given half extents (4 vertices per face so edges stay sharp)."""
        hx, hy, hz = half_xyz
        corners = np.array(
            [[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        )
        # Each face as 4 corner indices, counter-clockwise from outside.
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        vertices = np.concatenate([corners[list(q)] for q in quads])
        faces = np.array(
            [[4 * i, 4 * i + 1, 4 * i + 2] for i in range(6)]
            + [[4 * i, 4 * i + 2, 4 * i + 3] for i in range(6)]
        )
        return self._add(vertices, faces, pos, euler_deg)

    def prism(
        self,
        radius: float,
        half_height: float,
        pos=(0.0, 0.0, 0.0),
        euler_deg=(0.0, 0.0, 0.0),
        sides: int = 8,
        radius_top: float | None = None,
        scale_xy: tuple[float, float] = (1.0, 1.0),
    ) -> MeshBuilder:
        """Adds an n-sided prism along z (a cylinder; a frustum or cone when `radius_top` differs)."""
        top = radius if radius_top is None else radius_top
        angles = np.arange(sides) * (2 * math.pi / sides) + math.pi / sides
        ring = np.stack([np.cos(angles) * scale_xy[0], np.sin(angles) * scale_xy[1]], axis=1)
        bottom_ring = np.column_stack([ring * radius, np.full(sides, -half_height)])
        top_ring = np.column_stack([ring * top, np.full(sides, half_height)])
        vertices = [bottom_ring, top_ring]  # sides share these: smooth around, sharp at the caps
        faces = []
        for i in range(sides):
            j = (i + 1) % sides
            faces += [[i, j, sides + j], [i, sides + j, sides + i]]
        base = 2 * sides
        vertices += [bottom_ring, np.array([[0.0, 0.0, -half_height]])]
        faces += [[base + (i + 1) % sides, base + i, base + sides] for i in range(sides)]
        if top > 1e-9:
            base2 = base + sides + 1
            vertices += [top_ring, np.array([[0.0, 0.0, half_height]])]
            faces += [[base2 + i, base2 + (i + 1) % sides, base2 + sides] for i in range(sides)]
        return self._add(np.concatenate(vertices), np.array(faces), pos, euler_deg)

    def ellipsoid(
        self, radii, pos=(0.0, 0.0, 0.0), euler_deg=(0.0, 0.0, 0.0), slices: int = 8, stacks: int = 5
    ) -> MeshBuilder:
        """Adds a UV ellipsoid (a sphere when the radii are equal), smooth-shaded."""
        rx, ry, rz = radii
        vertices = [[0.0, 0.0, -rz]]
        for k in range(1, stacks):
            phi = -math.pi / 2 + math.pi * k / stacks
            for i in range(slices):
                theta = 2 * math.pi * i / slices
                vertices.append(
                    [
                        rx * math.cos(phi) * math.cos(theta),
                        ry * math.cos(phi) * math.sin(theta),
                        rz * math.sin(phi),
                    ]
                )
        vertices.append([0.0, 0.0, rz])
        top = len(vertices) - 1
        faces = [[0, 1 + (i + 1) % slices, 1 + i] for i in range(slices)]
        for k in range(stacks - 2):
            a, b = 1 + k * slices, 1 + (k + 1) * slices
            for i in range(slices):
                j = (i + 1) % slices
                faces += [[a + i, a + j, b + j], [a + i, b + j, b + i]]
        last = 1 + (stacks - 2) * slices
        faces += [[last + i, last + (i + 1) % slices, top] for i in range(slices)]
        return self._add(np.array(vertices), np.array(faces), pos, euler_deg)

    def ring(
        self,
        radius: float,
        thickness: float,
        depth: float,
        pos=(0.0, 0.0, 0.0),
        euler_deg=(0.0, 0.0, 0.0),
        segments: int = 10,
        arc_deg: float = 360.0,
        scale_xy: tuple[float, float] = (1.0, 1.0),
    ) -> MeshBuilder:
        """Adds a ring (or an arc) in the local xy-plane built from `segments` boxes."""
        step = arc_deg / segments
        rot = rotation(euler_deg)
        for i in range(segments):
            angle = math.radians(step * (i + 0.5) - arc_deg / 2 if arc_deg < 360 else step * i)
            cx, cy = radius * math.cos(angle) * scale_xy[0], radius * math.sin(angle) * scale_xy[1]
            length = 2 * math.pi * radius * max(scale_xy) * step / 360 * 1.08
            center = rot @ np.array([cx, cy, 0.0]) + np.asarray(pos, dtype=np.float64)
            sub = MeshBuilder().box(
                (thickness / 2, length / 2, depth / 2), euler_deg=(0.0, 0.0, math.degrees(angle))
            )
            mesh = sub.build()
            self._add(mesh.vertices @ rot.T, mesh.faces, center, (0.0, 0.0, 0.0))
        return self

    def wedge(self, half_xyz, pos=(0.0, 0.0, 0.0), euler_deg=(0.0, 0.0, 0.0)) -> MeshBuilder:
        """Adds a right-triangular prism: the triangle (-x,-z), (+x,-z), (-x,+z) extruded along y (a fin, a sail)."""
        hx, hy, hz = half_xyz
        triangle = [(-hx, -hz), (hx, -hz), (-hx, hz)]
        front = [np.array([x, -hy, z]) for x, z in triangle]
        back = [np.array([x, hy, z]) for x, z in triangle]
        polygons = [front, back] + [
            [front[i], front[(i + 1) % 3], back[(i + 1) % 3], back[i]] for i in range(3)
        ]
        centroid = np.mean(front + back, axis=0)
        vertices, faces = [], []
        for polygon in polygons:
            # Wind every face counter-clockwise seen from outside (its normal points away from the centroid).
            normal = np.cross(polygon[1] - polygon[0], polygon[2] - polygon[0])
            if normal @ (np.mean(polygon, axis=0) - centroid) < 0:
                polygon = polygon[::-1]
            base = len(vertices)
            vertices += polygon
            faces += [[base, base + k, base + k + 1] for k in range(1, len(polygon) - 1)]
        return self._add(np.array(vertices), np.array(faces), pos, euler_deg)

    def bar(self, start, end, half_width: float) -> MeshBuilder:
        """Adds a square-section bar from point `start` to point `end` (a splayed leg, a strut)."""
        start, end = np.asarray(start, dtype=np.float64), np.asarray(end, dtype=np.float64)
        half_length = float(np.linalg.norm(end - start)) / 2
        return self.box(
            (half_width, half_width, half_length),
            pos=(start + end) / 2,
            euler_deg=pointing_euler_deg(end - start),
        )

    def build(self) -> Mesh:
        """Returns the merged mesh."""
        if not self._vertices:
            raise ValueError("MeshBuilder.build: no primitives were added")
        return Mesh(np.concatenate(self._vertices), np.concatenate(self._faces).astype(np.int32))
