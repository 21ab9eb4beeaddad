"""The 23 small objects of the Playroom, each built so a person can tell it apart at 96x72.

Each builder returns a `Shape` at medium size (see `sim.shapes` for the frame conventions).
"""

from __future__ import annotations

from sim.meshes import MeshBuilder
from sim.shapes import Collider, Part, Shape, shape


@shape("rubber duck")
def rubber_duck() -> Shape:
    """Returns a rubber duck: round body, head forward, orange beak, dark eyes."""
    body = MeshBuilder().ellipsoid((0.10, 0.08, 0.065), pos=(0, 0, 0.065)).ellipsoid(
        (0.055, 0.055, 0.055), pos=(0.06, 0, 0.15)
    ).box((0.03, 0.02, 0.02), pos=(-0.09, 0, 0.10), euler_deg=(0, -30, 0))
    beak = MeshBuilder().box((0.03, 0.025, 0.01), pos=(0.125, 0, 0.145))
    eyes = MeshBuilder().box((0.008, 0.008, 0.008), pos=(0.10, 0.03, 0.17)).box(
        (0.008, 0.008, 0.008), pos=(0.10, -0.03, 0.17)
    )
    return Shape(
        "rubber duck",
        parts=(Part(body.build()), Part(beak.build(), "beak"), Part(eyes.build(), "dark")),
        colliders=(
            Collider("ellipsoid", (0.10, 0.08, 0.065), pos=(0, 0, 0.065)),
            Collider("sphere", (0.055,), pos=(0.06, 0, 0.15)),
        ),
        mass_kg=0.2,
    )


@shape("car")
def car() -> Shape:
    """Returns a toy car: long body, raised cabin with dark windows, four dark wheels."""
    body = MeshBuilder().box((0.15, 0.07, 0.035), pos=(0, 0, 0.065)).box((0.08, 0.06, 0.03), pos=(-0.02, 0, 0.13))
    windows = MeshBuilder().box((0.081, 0.05, 0.018), pos=(-0.02, 0, 0.135)).box(
        (0.07, 0.061, 0.018), pos=(-0.02, 0, 0.135)
    )
    wheels = MeshBuilder()
    for x in (-0.095, 0.095):
        for y in (-0.07, 0.07):
            wheels.prism(0.035, 0.015, pos=(x, y, 0.035), euler_deg=(90, 0, 0))
    return Shape(
        "car",
        parts=(Part(body.build()), Part(windows.build(), "glass"), Part(wheels.build(), "dark")),
        colliders=(Collider("box", (0.15, 0.085, 0.055), pos=(0, 0, 0.055)), Collider("box", (0.08, 0.06, 0.03), pos=(-0.02, 0, 0.13))),
        mass_kg=0.4,
    )
