"""The 23 small objects of the Playroom, each built so a person can tell it apart at 96x72.

Each builder returns a `Shape` at medium size (see `sim.shapes` for the frame conventions). Budgets, for
the software rasterizer: at most 3 parts (draw calls), about 200 triangles and 4 colliders per object.
"""

from __future__ import annotations

import math

import numpy as np

from sim.meshes import MeshBuilder, pointing_euler_deg, rotation
from sim.shapes import Builder, Collider, Part, Shape, shape_registrar

BUILDERS: dict[str, Builder] = {}
"""Each small object type's shape builder, by catalogue name (gathered by `sim.shape_registry`)."""
shape = shape_registrar(BUILDERS)

# The 12 directions of an icosahedron's vertices: where a football's dark pentagons sit.
_GOLDEN = (1 + math.sqrt(5)) / 2
_ICOSAHEDRON = np.array(
    [(0, s1, s2 * _GOLDEN) for s1 in (-1, 1) for s2 in (-1, 1)]
    + [(s1, s2 * _GOLDEN, 0) for s1 in (-1, 1) for s2 in (-1, 1)]
    + [(s2 * _GOLDEN, 0, s1) for s1 in (-1, 1) for s2 in (-1, 1)],
    dtype=np.float64,
) / math.sqrt(1 + _GOLDEN**2)


def _wheels(
    builder: MeshBuilder, xs, y: float, radius: float, half_width: float, sides: int = 8
) -> MeshBuilder:
    """Adds a pair of wheels (at +y and -y) on each axle position in `xs`, resting on z=0."""
    # The polygon's lowest corner, not its circumcircle, touches the floor.
    z = -radius * min(math.sin(math.pi / sides + 2 * math.pi * k / sides) for k in range(sides))
    for x in xs:
        for side in (-1, 1):
            builder.prism(radius, half_width, pos=(x, side * y, z), euler_deg=(90, 0, 0), sides=sides)
    return builder


def _leaning(local_pos, lean_deg: float, origin_x: float) -> tuple[float, float, float]:
    """Returns where a point of a panel leaning back by `lean_deg` about its bottom edge ends up."""
    x, y, z = rotation((0.0, -lean_deg, 0.0)) @ np.asarray(local_pos, dtype=np.float64)
    return (float(x) + origin_x, float(y), float(z))


@shape("basketball")
def basketball() -> Shape:
    """Returns a basketball: a ball with dark seams round its equator and two meridians."""
    radius = 0.12
    ball = MeshBuilder().ellipsoid((radius,) * 3, pos=(0, 0, radius), slices=10, stacks=6)
    seams = MeshBuilder()
    seam = (radius * 1.02, radius * 1.02, 0.011)
    for euler in ((0, 0, 0), (90, 0, 0), (90, 0, 90)):
        seams.ellipsoid(seam, pos=(0, 0, radius), euler_deg=euler, slices=12, stacks=2)
    return Shape(
        "basketball",
        parts=(Part(ball.build()), Part(seams.build(), "dark")),
        colliders=(Collider("sphere", (radius,), pos=(0, 0, radius)),),
        mass_kg=0.6,
    )


@shape("football")
def football() -> Shape:
    """Returns a football: a slightly smaller ball covered in twelve dark pentagons."""
    radius = 0.11
    ball = MeshBuilder().ellipsoid((radius,) * 3, pos=(0, 0, radius), slices=8, stacks=6)
    patches = MeshBuilder()
    for direction in _ICOSAHEDRON:
        centre = np.array([0, 0, radius]) + direction * radius * 0.93
        patches.ellipsoid(
            (0.036, 0.036, 0.012),
            pos=tuple(centre),
            euler_deg=pointing_euler_deg(direction),
            slices=5,
            stacks=2,
        )
    return Shape(
        "football",
        parts=(Part(ball.build()), Part(patches.build(), "dark")),
        colliders=(Collider("sphere", (radius,), pos=(0, 0, radius)),),
        mass_kg=0.45,
    )


@shape("book")
def book() -> Shape:
    """Returns a closed hardback lying flat: coloured covers and spine around a block of light pages."""
    hx, hy, height, cover = 0.11, 0.15, 0.065, 0.008
    covers = MeshBuilder().box((hx, hy, cover / 2), pos=(0, 0, cover / 2))
    covers.box((hx, hy, cover / 2), pos=(0, 0, height - cover / 2))
    covers.box((hx, 0.01, height / 2), pos=(0, -hy + 0.01, height / 2))
    pages = MeshBuilder().box((hx - 0.006, hy - 0.008, height / 2 - cover), pos=(0, 0.002, height / 2))
    title = MeshBuilder().box((0.04, 0.07, 0.002), pos=(0.02, 0.01, height))
    return Shape(
        "book",
        parts=(Part(covers.build()), Part(pages.build(), "light"), Part(title.build(), "dark")),
        colliders=(Collider("box", (hx, hy, height / 2), pos=(0, 0, height / 2)),),
        mass_kg=0.5,
    )


@shape("cushion")
def cushion() -> Shape:
    """Returns a square cushion: a puffy pad swelling from square edges, a light button in the middle."""
    half, edge, puff = 0.16, 0.03, 0.065
    pad = MeshBuilder().box((half, half, edge), pos=(0, 0, edge + 0.005))
    pad.ellipsoid((half * 0.97, half * 0.97, puff), pos=(0, 0, puff), slices=8, stacks=4)
    for sx in (-1, 1):
        for sy in (-1, 1):
            pad.ellipsoid((0.03, 0.03, 0.02), pos=(sx * half, sy * half, edge), slices=4, stacks=2)
    button = MeshBuilder().ellipsoid((0.02, 0.02, 0.01), pos=(0, 0, 2 * puff - 0.004), slices=6, stacks=2)
    return Shape(
        "cushion",
        parts=(Part(pad.build()), Part(button.build(), "light")),
        colliders=(
            Collider("box", (half, half, edge + 0.005), pos=(0, 0, edge + 0.005)),
            Collider("ellipsoid", (half * 0.97, half * 0.97, puff), pos=(0, 0, puff)),
        ),
        mass_kg=0.3,
    )


@shape("hairdryer")
def hairdryer() -> Shape:
    """Returns a hairdryer standing on its handle: a horizontal barrel with a dark nozzle and back vent."""
    barrel_z = 0.2
    body = MeshBuilder().prism(0.05, 0.085, pos=(-0.01, 0, barrel_z), euler_deg=(0, 90, 0), sides=10)
    body.box((0.028, 0.032, 0.08), pos=(-0.02, 0, 0.09), euler_deg=(0, -10, 0))
    body.prism(0.05, 0.012, pos=(-0.02, 0, 0.012), sides=8, radius_top=0.04, scale_xy=(1.0, 0.9))
    dark = MeshBuilder().prism(
        0.04, 0.03, pos=(0.1, 0, barrel_z), euler_deg=(0, 90, 0), sides=8, radius_top=0.028
    )
    dark.prism(0.042, 0.006, pos=(-0.096, 0, barrel_z), euler_deg=(0, 90, 0), sides=8)
    buttons = MeshBuilder().box((0.006, 0.012, 0.02), pos=(0.01, 0, 0.12), euler_deg=(0, -10, 0))
    return Shape(
        "hairdryer",
        parts=(Part(body.build()), Part(dark.build(), "dark"), Part(buttons.build(), "metal")),
        colliders=(
            Collider("capsule", (0.05, 0.08), pos=(0.0, 0, barrel_z), euler_deg=(0, 90, 0)),
            Collider("box", (0.03, 0.032, 0.08), pos=(-0.02, 0, 0.09), euler_deg=(0, -10, 0)),
            Collider("box", (0.05, 0.045, 0.012), pos=(-0.02, 0, 0.012)),
        ),
        mass_kg=0.5,
    )


@shape("headphones")
def headphones() -> Shape:
    """Returns headphones standing on their ear cups, the headband arching over the top."""
    cup_r, cup_y, band_r, band_z = 0.05, 0.1, 0.092, 0.105
    body = MeshBuilder().ring(
        band_r, 0.018, 0.036, pos=(0, 0, band_z), euler_deg=(0, -90, 0), segments=6, arc_deg=200
    )
    for side in (-1, 1):
        body.prism(cup_r, 0.022, pos=(0, side * cup_y, cup_r), euler_deg=(90, 0, 0), sides=8)
    pads = MeshBuilder()
    for side in (-1, 1):
        pads.prism(cup_r * 0.85, 0.01, pos=(0, side * (cup_y - 0.025), cup_r), euler_deg=(90, 0, 0), sides=6)
    return Shape(
        "headphones",
        parts=(Part(body.build()), Part(pads.build(), "dark")),
        colliders=(
            Collider("box", (cup_r, 0.025, cup_r), pos=(0, -cup_y, cup_r)),
            Collider("box", (cup_r, 0.025, cup_r), pos=(0, cup_y, cup_r)),
            # Fills the arch too, so that a ray aimed between the cups still grasps the headphones.
            Collider("box", (0.018, cup_y - 0.025, 0.06), pos=(0, 0, band_z + band_r - 0.06)),
        ),
        mass_kg=0.3,
    )


@shape("mug")
def mug() -> Shape:
    """Returns a mug: a cylinder with a side handle and dark coffee showing at the open top."""
    radius, half_h = 0.06, 0.065
    body = MeshBuilder().prism(radius, half_h, pos=(0, 0, half_h), sides=10)
    body.ring(0.038, 0.014, 0.018, pos=(0, radius, half_h), euler_deg=(0, 90, 90), segments=5, arc_deg=200)
    coffee = MeshBuilder().prism(radius * 0.82, 0.002, pos=(0, 0, 2 * half_h + 0.001), sides=10)
    return Shape(
        "mug",
        parts=(Part(body.build()), Part(coffee.build(), "dark")),
        colliders=(
            Collider("cylinder", (radius, half_h), pos=(0, 0, half_h)),
            Collider("box", (0.009, 0.022, 0.038), pos=(0, radius + 0.02, half_h)),
        ),
        mass_kg=0.3,
    )


@shape("picture frame")
def picture_frame() -> Shape:
    """Returns a picture frame on a back strut: a coloured frame round a sky-and-hill picture."""
    lean, hy, hz, depth = 12.0, 0.13, 0.15, 0.024
    origin_x = 0.05  # centres the footprint between the frame's front and the strut's foot

    def at(x, y, z):
        return _leaning((x, y, z), lean, origin_x)

    frame = MeshBuilder()
    for y in (-hy + 0.017, hy - 0.017):
        frame.box((depth / 2, 0.017, hz), pos=at(depth / 2, y, hz), euler_deg=(0, -lean, 0))
    for z in (0.017, 2 * hz - 0.017):
        frame.box((depth / 2, hy - 0.034, 0.017), pos=at(depth / 2, 0, z), euler_deg=(0, -lean, 0))
    strut_top = at(0.0, 0, 1.2 * hz)
    frame.bar(strut_top, (strut_top[0] - 0.11, 0, 0.008), 0.008)
    sky = MeshBuilder().box(
        (depth / 3, hy - 0.03, hz * 0.55), pos=at(depth / 2, 0, hz * 1.42), euler_deg=(0, -lean, 0)
    )
    hill = MeshBuilder().box(
        (depth / 3, hy - 0.03, hz * 0.46), pos=at(depth / 2, 0, hz * 0.49), euler_deg=(0, -lean, 0)
    )
    strut_dir = np.array(strut_top) - np.array((strut_top[0] - 0.11, 0, 0.008))
    return Shape(
        "picture frame",
        parts=(Part(frame.build()), Part(sky.build(), "glass"), Part(hill.build(), "leaf")),
        colliders=(
            Collider("box", (depth / 2, hy, hz), pos=at(depth / 2, 0, hz), euler_deg=(0, -lean, 0)),
            Collider(
                "box",
                (0.008, 0.008, float(np.linalg.norm(strut_dir)) / 2),
                pos=tuple((np.array(strut_top) + (strut_top[0] - 0.11, 0, 0.008)) / 2),
                euler_deg=pointing_euler_deg(strut_dir),
            ),
        ),
        mass_kg=0.3,
    )


@shape("potted plant")
def potted_plant() -> Shape:
    """Returns a potted plant: a coloured flower pot with a rim, dark soil and a spray of green leaves."""
    pot = MeshBuilder().prism(0.065, 0.075, pos=(0, 0, 0.075), sides=8, radius_top=0.09)
    pot.prism(0.1, 0.015, pos=(0, 0, 0.15), sides=8)
    soil = MeshBuilder().prism(0.088, 0.003, pos=(0, 0, 0.165), sides=8)
    leaves = MeshBuilder()
    for k in range(6):
        yaw = 60 * k + 15
        tilt = 35 if k % 2 else 20
        direction = rotation((0, 0, yaw)) @ np.array(
            [math.sin(math.radians(tilt)), 0, math.cos(math.radians(tilt))]
        )
        leaves.ellipsoid(
            (0.018, 0.045, 0.1),
            pos=tuple(np.array([0, 0, 0.17]) + direction * 0.085),
            euler_deg=(*pointing_euler_deg(direction)[:2], yaw),
            slices=4,
            stacks=3,
        )
    return Shape(
        "potted plant",
        parts=(Part(pot.build()), Part(soil.build(), "dark"), Part(leaves.build(), "leaf")),
        colliders=(
            Collider("cylinder", (0.09, 0.085), pos=(0, 0, 0.085)),
            Collider("ellipsoid", (0.08, 0.08, 0.1), pos=(0, 0, 0.26)),
        ),
        mass_kg=0.8,
    )


@shape("table lamp")
def table_lamp() -> Shape:
    """Returns a table lamp: a round base, a thin metal stem and a big coloured shade lit inside."""
    body = MeshBuilder().prism(0.075, 0.015, pos=(0, 0, 0.015), sides=10, radius_top=0.065)
    body.prism(0.125, 0.075, pos=(0, 0, 0.285), sides=10, radius_top=0.075)
    stem = MeshBuilder().prism(0.012, 0.11, pos=(0, 0, 0.14), sides=6)
    glow = MeshBuilder().prism(0.068, 0.002, pos=(0, 0, 0.36), sides=10)
    glow.ellipsoid((0.035, 0.035, 0.04), pos=(0, 0, 0.25), slices=6, stacks=3)
    return Shape(
        "table lamp",
        parts=(Part(body.build()), Part(stem.build(), "metal"), Part(glow.build(), "light")),
        colliders=(
            Collider("cylinder", (0.075, 0.015), pos=(0, 0, 0.015)),
            Collider("cylinder", (0.012, 0.1), pos=(0, 0, 0.13)),
            Collider("cylinder", (0.11, 0.075), pos=(0, 0, 0.285)),
        ),
        mass_kg=0.8,
    )


@shape("teddy")
def teddy() -> Shape:
    """Returns a sitting teddy bear: round body and head, ears, arms, legs forward, light muzzle."""
    fur = MeshBuilder().ellipsoid((0.075, 0.085, 0.095), pos=(-0.01, 0, 0.095), slices=6, stacks=3)
    fur.ellipsoid((0.065, 0.07, 0.062), pos=(0.0, 0, 0.235), slices=7, stacks=4)
    for side in (-1, 1):
        fur.ellipsoid((0.014, 0.026, 0.026), pos=(-0.005, side * 0.055, 0.29), slices=6, stacks=2)
        fur.ellipsoid(
            (0.026, 0.026, 0.062),
            pos=(0.03, side * 0.085, 0.12),
            euler_deg=(side * -25, 20, 0),
            slices=4,
            stacks=3,
        )
        fur.ellipsoid((0.075, 0.034, 0.034), pos=(0.065, side * 0.05, 0.034), slices=5, stacks=3)
    muzzle = MeshBuilder().ellipsoid((0.03, 0.035, 0.026), pos=(0.055, 0, 0.22), slices=5, stacks=3)
    features = MeshBuilder()
    for side in (-1, 1):
        features.ellipsoid((0.008, 0.009, 0.009), pos=(0.058, side * 0.027, 0.255), slices=3, stacks=2)
    features.ellipsoid((0.01, 0.012, 0.009), pos=(0.085, 0, 0.228), slices=3, stacks=2)
    return Shape(
        "teddy",
        parts=(Part(fur.build()), Part(muzzle.build(), "light"), Part(features.build(), "dark")),
        colliders=(
            Collider("ellipsoid", (0.075, 0.1, 0.095), pos=(-0.01, 0, 0.095)),
            Collider("sphere", (0.065,), pos=(0.0, 0, 0.235)),
            Collider("box", (0.07, 0.085, 0.034), pos=(0.07, 0, 0.034)),
        ),
        mass_kg=0.3,
    )


@shape("boat")
def boat() -> Shape:
    """Returns a sailing boat: a pointed coloured hull, a mast with a tall light mainsail and a jib."""
    mast_x = 0.02
    hull = MeshBuilder().prism(
        0.15,
        0.04,
        pos=(-0.017, 0, 0.04),
        euler_deg=(0, 0, 180),
        sides=5,
        radius_top=0.18,
        scale_xy=(1.0, 0.45),
    )
    sails = MeshBuilder().wedge((0.075, 0.003, 0.12), pos=(mast_x - 0.075, 0, 0.215), euler_deg=(0, 0, 180))
    sails.wedge((0.05, 0.003, 0.09), pos=(mast_x + 0.055, 0, 0.185))
    mast = MeshBuilder().box((0.006, 0.006, 0.14), pos=(mast_x, 0, 0.22))
    mast.box((0.078, 0.005, 0.005), pos=(mast_x - 0.075, 0, 0.092))
    return Shape(
        "boat",
        parts=(Part(hull.build()), Part(sails.build(), "light"), Part(mast.build(), "wood")),
        colliders=(
            Collider("box", (0.17, 0.07, 0.04), pos=(0.0, 0, 0.04)),
            Collider("box", (0.13, 0.006, 0.12), pos=(mast_x - 0.02, 0, 0.215)),
        ),
        mass_kg=0.3,
    )


@shape("bus")
def bus() -> Shape:
    """Returns a toy bus: a long tall box with a band of windows all round and four dark wheels."""
    hx, hy, bottom, top = 0.18, 0.07, 0.022, 0.19
    body = MeshBuilder().box((hx, hy, (top - bottom) / 2), pos=(0, 0, (top + bottom) / 2))
    for x in (-0.09, 0.0, 0.09):
        body.box((0.007, hy + 0.003, 0.026), pos=(x, 0, 0.14))
    windows = MeshBuilder().box((hx + 0.002, hy + 0.0015, 0.025), pos=(0, 0, 0.14))
    windows.box((hx + 0.002, 0.05, 0.04), pos=(0, 0, 0.125))
    wheels = _wheels(MeshBuilder(), (-0.11, 0.11), hy, 0.032, 0.012, sides=8)
    return Shape(
        "bus",
        parts=(Part(body.build()), Part(windows.build(), "glass"), Part(wheels.build(), "dark")),
        colliders=(Collider("box", (hx, hy + 0.012, top / 2), pos=(0, 0, top / 2)),),
        mass_kg=0.5,
    )


@shape("train")
def train() -> Shape:
    """Returns a toy steam engine: a round boiler with a dark funnel, a tall cab at the back, six wheels."""
    body = MeshBuilder().box((0.17, 0.062, 0.022), pos=(0, 0, 0.058))
    body.prism(0.052, 0.11, pos=(0.055, 0, 0.13), euler_deg=(0, 90, 0), sides=8)
    body.box((0.06, 0.068, 0.085), pos=(-0.115, 0, 0.165))
    dark = MeshBuilder().box((0.072, 0.075, 0.009), pos=(-0.115, 0, 0.255))
    dark.prism(0.02, 0.035, pos=(0.125, 0, 0.205), sides=6, radius_top=0.03)
    dark.wedge((0.02, 0.06, 0.025), pos=(0.18, 0, 0.03), euler_deg=(0, 0, 180))
    for x in (-0.12, -0.01, 0.1):
        dark.prism(0.036, 0.07, pos=(x, 0, 0.036), euler_deg=(90, 0, 0), sides=6)
    glass = (
        MeshBuilder()
        .box((0.04, 0.0685, 0.025), pos=(-0.115, 0, 0.2))
        .box((0.0605, 0.045, 0.025), pos=(-0.115, 0, 0.2))
    )
    return Shape(
        "train",
        parts=(Part(body.build()), Part(dark.build(), "dark"), Part(glass.build(), "glass")),
        colliders=(
            Collider("box", (0.19, 0.07, 0.08), pos=(0, 0, 0.08)),
            Collider("box", (0.072, 0.075, 0.05), pos=(-0.115, 0, 0.21)),
            Collider("cylinder", (0.022, 0.05), pos=(0.125, 0, 0.19)),
        ),
        mass_kg=0.6,
    )


@shape("carriage")
def carriage() -> Shape:
    """Returns a fairy-tale carriage: a round coach body with a door window and a crown, on four big wheels."""
    coach = MeshBuilder().ellipsoid((0.125, 0.074, 0.095), pos=(0, 0, 0.145), slices=8, stacks=4)
    coach.prism(0.02, 0.012, pos=(0, 0, 0.25), sides=4, radius_top=0.03)
    glass = MeshBuilder().box((0.035, 0.071, 0.03), pos=(0, 0, 0.175))
    dark = _wheels(MeshBuilder(), (-0.085, 0.085), 0.08, 0.062, 0.006, sides=7)
    return Shape(
        "carriage",
        parts=(Part(coach.build()), Part(glass.build(), "glass"), Part(dark.build(), "dark")),
        colliders=(
            Collider("ellipsoid", (0.125, 0.074, 0.095), pos=(0, 0, 0.145)),
            Collider("box", (0.15, 0.09, 0.04), pos=(0.0, 0, 0.04)),
        ),
        mass_kg=0.4,
    )


@shape("helicopter")
def helicopter() -> Shape:
    """Returns a helicopter: a round cabin with a glass front, a tail boom and fin, skids and a rotor."""
    body = MeshBuilder().ellipsoid((0.1, 0.07, 0.065), pos=(0.03, 0, 0.1), slices=8, stacks=5)
    body.prism(0.028, 0.065, pos=(-0.12, 0, 0.115), euler_deg=(0, 90, 0), sides=4, radius_top=0.04)
    body.wedge((0.025, 0.004, 0.045), pos=(-0.175, 0, 0.165))
    glass = MeshBuilder().ellipsoid((0.06, 0.058, 0.05), pos=(0.075, 0, 0.115), slices=6, stacks=3)
    dark = MeshBuilder()
    for yaw in (45, -45):
        dark.box((0.2, 0.013, 0.003), pos=(0.03, 0, 0.18), euler_deg=(0, 0, yaw))
    for side in (-1, 1):
        dark.box((0.1, 0.007, 0.006), pos=(0.03, side * 0.06, 0.006))
    for x in (-0.01, 0.07):
        dark.box((0.006, 0.065, 0.02), pos=(x, 0, 0.025))
    dark.box((0.004, 0.006, 0.035), pos=(-0.19, 0.008, 0.17))
    return Shape(
        "helicopter",
        parts=(Part(body.build()), Part(glass.build(), "glass"), Part(dark.build(), "dark")),
        colliders=(
            Collider("ellipsoid", (0.1, 0.07, 0.065), pos=(0.03, 0, 0.1)),
            Collider("box", (0.06, 0.02, 0.04), pos=(-0.13, 0, 0.13)),
            Collider("box", (0.1, 0.067, 0.02), pos=(0.03, 0, 0.02)),
            Collider("box", (0.14, 0.14, 0.004), pos=(0.03, 0, 0.18)),
        ),
        mass_kg=0.4,
    )


@shape("keyboard")
def keyboard() -> Shape:
    """Returns a toy piano keyboard: a coloured case, a strip of white keys with black keys on it."""
    hx, hy = 0.08, 0.19
    case = MeshBuilder().box((hx, hy, 0.025), pos=(0, 0, 0.025))
    case.box((0.025, hy, 0.04), pos=(-hx + 0.025, 0, 0.04))
    white = MeshBuilder().box((0.05, hy - 0.015, 0.007), pos=(hx - 0.052, 0, 0.055))
    black = MeshBuilder()
    key_width = 2 * (hy - 0.015) / 14
    for k in range(13):
        if k % 7 in (2, 6):  # no black key between E-F and B-C
            continue
        y = -hy + 0.015 + key_width * (k + 1)
        black.box((0.028, 0.0065, 0.006), pos=(hx - 0.072, y, 0.066))
    black.box((0.012, 0.035, 0.003), pos=(-hx + 0.03, 0.11, 0.08))
    return Shape(
        "keyboard",
        parts=(Part(case.build()), Part(white.build(), "light"), Part(black.build(), "dark")),
        colliders=(Collider("box", (hx, hy, 0.035), pos=(0, 0, 0.035)),),
        mass_kg=0.6,
    )


@shape("plane")
def plane() -> Shape:
    """Returns a toy airliner: a long round fuselage with a nose cone, swept wings and a tail fin."""
    z = 0.055
    body = MeshBuilder().prism(0.032, 0.12, pos=(-0.01, 0, z), euler_deg=(0, 90, 0), sides=8)
    body.prism(0.032, 0.035, pos=(0.145, 0, z), euler_deg=(0, 90, 0), sides=8, radius_top=0.008)
    body.prism(0.032, 0.03, pos=(-0.16, 0, z + 0.006), euler_deg=(0, -90, 0), sides=8, radius_top=0.01)
    for side in (-1, 1):
        body.box((0.035, 0.095, 0.005), pos=(-0.005, side * 0.095, z - 0.012), euler_deg=(0, 0, side * 25))
        body.box((0.018, 0.045, 0.004), pos=(-0.158, side * 0.045, z + 0.012), euler_deg=(0, 0, side * 25))
    body.wedge((0.03, 0.004, 0.045), pos=(-0.165, 0, z + 0.065))
    glass = MeshBuilder().box((0.1, 0.0325, 0.006), pos=(-0.01, 0, z + 0.01))
    glass.box((0.012, 0.02, 0.008), pos=(0.14, 0, z + 0.017), euler_deg=(0, -30, 0))
    gear = MeshBuilder()
    gear.box((0.01, 0.045, 0.006), pos=(0.0, 0, 0.012))
    gear.box((0.01, 0.008, 0.012), pos=(0.13, 0, 0.012))
    return Shape(
        "plane",
        parts=(Part(body.build()), Part(glass.build(), "glass"), Part(gear.build(), "dark")),
        colliders=(
            Collider("box", (0.19, 0.032, 0.032), pos=(0, 0, z)),
            Collider("box", (0.04, 0.18, 0.006), pos=(-0.01, 0, z - 0.012)),
            Collider("box", (0.03, 0.005, 0.045), pos=(-0.165, 0, z + 0.065)),
            Collider("box", (0.075, 0.05, 0.012), pos=(0.065, 0, 0.012)),
        ),
        mass_kg=0.3,
    )


@shape("robot")
def robot() -> Shape:
    """Returns a toy robot: box torso, arms and head, metal legs and antenna, dark eyes and chest panel."""
    body = MeshBuilder().box((0.05, 0.08, 0.07), pos=(0, 0, 0.18))
    body.box((0.045, 0.06, 0.045), pos=(0, 0, 0.3))
    for side in (-1, 1):
        body.box((0.022, 0.02, 0.06), pos=(0, side * 0.102, 0.17))
    metal = MeshBuilder()
    for side in (-1, 1):
        metal.box((0.022, 0.022, 0.05), pos=(0, side * 0.04, 0.06))
    metal.box((0.025, 0.03, 0.01), pos=(0, 0, 0.253))
    metal.box((0.004, 0.004, 0.02), pos=(0, 0, 0.36))
    metal.ellipsoid((0.01, 0.01, 0.01), pos=(0, 0, 0.38), slices=4, stacks=2)
    dark = MeshBuilder()
    for side in (-1, 1):
        dark.box((0.035, 0.03, 0.011), pos=(0.012, side * 0.04, 0.011))
        dark.box((0.003, 0.012, 0.01), pos=(0.046, side * 0.024, 0.31))
    dark.box((0.003, 0.04, 0.025), pos=(0.051, 0, 0.19))
    dark.box((0.003, 0.025, 0.004), pos=(0.046, 0, 0.28))
    return Shape(
        "robot",
        parts=(Part(body.build()), Part(metal.build(), "metal"), Part(dark.build(), "dark")),
        colliders=(
            Collider("box", (0.047, 0.07, 0.055), pos=(0.012, 0, 0.055)),
            Collider("box", (0.05, 0.122, 0.07), pos=(0, 0, 0.18)),
            Collider("box", (0.045, 0.06, 0.06), pos=(0, 0, 0.31)),
        ),
        mass_kg=0.6,
    )


@shape("rocket")
def rocket() -> Shape:
    """Returns a toy rocket standing on four fins: a tall body, a light nose cone, a porthole."""
    radius = 0.048
    body = MeshBuilder().prism(radius, 0.12, pos=(0, 0, 0.16), sides=8)
    for k in range(4):
        angle = math.radians(90 * k + 45)
        body.wedge(
            (0.04, 0.005, 0.065),
            pos=((radius + 0.035) * math.cos(angle), (radius + 0.035) * math.sin(angle), 0.065),
            euler_deg=(0, 0, 90 * k + 45),
        )
    light = MeshBuilder().prism(radius, 0.058, pos=(0, 0, 0.338), sides=8, radius_top=0.0)
    light.prism(0.03, 0.02, pos=(0, 0, 0.02), sides=8, radius_top=radius * 0.8)
    light.prism(radius * 1.04, 0.008, pos=(0, 0, 0.27), sides=8)
    glass = MeshBuilder().prism(0.02, 0.004, pos=(radius, 0, 0.215), euler_deg=(0, 90, 0), sides=8)
    return Shape(
        "rocket",
        parts=(Part(body.build()), Part(light.build(), "light"), Part(glass.build(), "glass")),
        colliders=(
            Collider("cylinder", (radius, 0.16), pos=(0, 0, 0.24)),
            Collider("box", (0.11, 0.005, 0.045), pos=(0, 0, 0.045), euler_deg=(0, 0, 45)),
            Collider("box", (0.11, 0.005, 0.045), pos=(0, 0, 0.045), euler_deg=(0, 0, -45)),
        ),
        mass_kg=0.4,
    )


@shape("racket")
def racket() -> Shape:
    """Returns a tennis racket lying flat: an oval coloured frame round light strings, and a handle."""
    head_x, head_rx, head_ry = 0.075, 0.105, 0.085
    frame = MeshBuilder().ring(
        1.0, 0.014, 0.032, pos=(head_x, 0, 0.016), segments=8, scale_xy=(head_rx, head_ry)
    )
    frame.box((0.06, 0.006, 0.012), pos=(-0.045, 0.015, 0.018), euler_deg=(0, 0, -16))
    frame.box((0.06, 0.006, 0.012), pos=(-0.045, -0.015, 0.018), euler_deg=(0, 0, 16))
    frame.prism(0.016, 0.035, pos=(-0.07, 0, 0.022), euler_deg=(0, 90, 0), sides=6)
    strings = MeshBuilder().prism(
        1.0, 0.003, pos=(head_x, 0, 0.016), sides=8, scale_xy=(head_rx - 0.006, head_ry - 0.006)
    )
    grip = MeshBuilder().prism(0.0305, 0.045, pos=(-0.15, 0, 0.0305), euler_deg=(0, 90, 0), sides=6)
    return Shape(
        "racket",
        parts=(Part(frame.build()), Part(strings.build(), "light"), Part(grip.build(), "dark")),
        colliders=(
            Collider("cylinder", (head_ry, 0.016), pos=(head_x, 0, 0.016)),
            Collider("box", (0.1, 0.026, 0.03), pos=(-0.095, 0, 0.03)),
        ),
        mass_kg=0.3,
    )


@shape("rubber duck")
def rubber_duck() -> Shape:
    """Returns a rubber duck: round body, head forward, orange beak, dark eyes."""
    body = (
        MeshBuilder()
        .ellipsoid((0.10, 0.08, 0.065), pos=(0, 0, 0.065))
        .ellipsoid((0.055, 0.055, 0.055), pos=(0.06, 0, 0.15))
        .box((0.03, 0.02, 0.02), pos=(-0.09, 0, 0.10), euler_deg=(0, -30, 0))
    )
    beak = MeshBuilder().box((0.03, 0.025, 0.01), pos=(0.125, 0, 0.145))
    eyes = (
        MeshBuilder()
        .box((0.008, 0.008, 0.008), pos=(0.10, 0.03, 0.17))
        .box((0.008, 0.008, 0.008), pos=(0.10, -0.03, 0.17))
    )
    return Shape(
        "rubber duck",
        parts=(Part(body.build()), Part(beak.build(), "beak"), Part(eyes.build(), "dark")),
        colliders=(
            Collider("ellipsoid", (0.10, 0.08, 0.065), pos=(0, 0, 0.065)),
            Collider("sphere", (0.055,), pos=(0.06, 0, 0.15)),
            Collider("box", (0.03, 0.025, 0.01), pos=(0.125, 0, 0.145)),
            # A flat base under the round body: it settles at once instead of rocking.
            Collider("box", (0.07, 0.05, 0.01), pos=(0, 0, 0.01)),
        ),
        mass_kg=0.2,
    )


@shape("car")
def car() -> Shape:
    """Returns a toy car: long body, raised cabin with dark windows, four dark wheels."""
    body = (
        MeshBuilder()
        .box((0.15, 0.07, 0.035), pos=(0, 0, 0.065))
        .box((0.08, 0.06, 0.03), pos=(-0.02, 0, 0.13))
    )
    windows = (
        MeshBuilder()
        .box((0.081, 0.05, 0.018), pos=(-0.02, 0, 0.135))
        .box((0.07, 0.061, 0.018), pos=(-0.02, 0, 0.135))
    )
    wheels = _wheels(MeshBuilder(), (-0.095, 0.095), 0.07, 0.035, 0.015)
    return Shape(
        "car",
        parts=(Part(body.build()), Part(windows.build(), "glass"), Part(wheels.build(), "dark")),
        colliders=(
            Collider("box", (0.15, 0.085, 0.055), pos=(0, 0, 0.055)),
            Collider("box", (0.08, 0.06, 0.03), pos=(-0.02, 0, 0.13)),
        ),
        mass_kg=0.4,
    )
