"""The 10 furniture types of the Playroom: static, placed with their back (-x) against a wall.

Each builder returns a `Shape` at medium size (see `sim.shapes` for the frame conventions); `surfaces`
say where small objects may be placed at reset. Storage box and chest are open containers.
"""

from __future__ import annotations

from sim.meshes import MeshBuilder
from sim.shapes import Collider, Part, Shape, Surface, shape


@shape("dining table")
def dining_table() -> Shape:
    """Returns a dining table: a thick top on four legs, with room underneath."""
    top = MeshBuilder().box((0.45, 0.7, 0.03), pos=(0, 0, 0.72))
    legs = MeshBuilder()
    colliders = [Collider("box", (0.45, 0.7, 0.03), pos=(0, 0, 0.72))]
    for x in (-0.4, 0.4):
        for y in (-0.65, 0.65):
            legs.box((0.03, 0.03, 0.345), pos=(x, y, 0.345))
            colliders.append(Collider("box", (0.03, 0.03, 0.345), pos=(x, y, 0.345)))
    return Shape(
        "dining table",
        parts=(Part(top.build()), Part(legs.build(), "wood")),
        colliders=tuple(colliders),
        surfaces=(Surface((0, 0), (0.35, 0.6), 0.75),),
    )


@shape("storage box")
def storage_box() -> Shape:
    """Returns an open storage box: a floor and four low walls, open on top."""
    walls = MeshBuilder()
    colliders = []
    parts = [((0, 0, 0.01), (0.3, 0.3, 0.01))]
    parts += [((x, 0, 0.15), (0.02, 0.3, 0.15)) for x in (-0.28, 0.28)]
    parts += [((0, y, 0.15), (0.26, 0.02, 0.15)) for y in (-0.28, 0.28)]
    for pos, half in parts:
        walls.box(half, pos=pos)
        colliders.append(Collider("box", half, pos=pos))
    return Shape(
        "storage box",
        parts=(Part(walls.build()),),
        colliders=tuple(colliders),
        surfaces=(Surface((0, 0), (0.2, 0.2), 0.02, container=True),),
    )
