"""The 10 furniture types of the Playroom: static, placed with their back (-x) against a wall.

Each builder returns a `Shape` at medium size (see `sim.shapes` for the frame conventions); `surfaces`
say where small objects may be placed at reset. Storage box and chest are open containers. Budgets, for
the software rasterizer: at most 4 parts (draw calls) and about 250 triangles per item; colliders are
boxes, as many as the item's function needs (open space under a table, an open top on a container).
"""

from __future__ import annotations

from sim.meshes import MeshBuilder
from sim.shapes import Builder, Collider, Part, Shape, Surface, shape_registrar

BUILDERS: dict[str, Builder] = {}
"""Each furniture type's shape builder, by catalogue name (gathered by `sim.shape_registry`)."""
shape = shape_registrar(BUILDERS)

PLACE_MARGIN_M = 0.15
"""Radius of the largest small object a surface must hold entirely: surfaces are inset by this much."""


def _solid(builder: MeshBuilder, colliders: list[Collider], half, pos) -> MeshBuilder:
    """Adds a box that is both seen and collided with."""
    colliders.append(Collider("box", tuple(half), pos=tuple(pos)))
    return builder.box(half, pos=pos)


def _inset(center_xy, free_half_xy, z_m: float, container: bool = False, clearance_m: float = 1.0) -> Surface:
    """Returns a surface over a free rectangle, inset so a PLACE_MARGIN_M-radius object fits inside it."""
    half = tuple(max(h - PLACE_MARGIN_M, 0.01) for h in free_half_xy)
    return Surface(tuple(center_xy), half, z_m, container=container, clearance_m=clearance_m)


@shape("arm chair")
def arm_chair() -> Shape:
    """Returns an arm chair: a deep padded seat between two thick rolled arms, a high back, short feet."""
    colliders: list[Collider] = []
    body = MeshBuilder()
    _solid(body, colliders, (0.39, 0.3, 0.19), (0.02, 0, 0.24))  # seat base and cushion, top at 0.43
    for side in (-1, 1):
        _solid(body, colliders, (0.4, 0.11, 0.27), (0.0, side * 0.34, 0.32))
        body.prism(0.1, 0.4, pos=(0.0, side * 0.34, 0.6), euler_deg=(0, 90, 0), sides=6, scale_xy=(0.6, 1.1))
    _solid(body, colliders, (0.1, 0.45, 0.42), (-0.3, 0, 0.5))
    body.box((0.3, 0.225, 0.035), pos=(0.09, 0, 0.46))  # seat cushion
    body.box((0.06, 0.22, 0.2), pos=(-0.165, 0, 0.68), euler_deg=(0, -8, 0))
    feet = MeshBuilder()
    for x in (-0.35, 0.35):
        for y in (-0.4, 0.4):
            _solid(feet, colliders, (0.035, 0.035, 0.03), (x, y, 0.03))
    return Shape(
        "arm chair",
        parts=(Part(body.build()), Part(feet.build(), "dark")),
        colliders=(*colliders, Collider("box", (0.3, 0.225, 0.035), pos=(0.09, 0, 0.46))),
        surfaces=(_inset((0.1, 0), (0.27, 0.225), 0.495),),
    )


@shape("chair")
def chair() -> Shape:
    """Returns a dining chair: a square seat on four wooden legs, a high slatted back rising at -x."""
    colliders: list[Collider] = []
    seat_z, half = 0.46, 0.23
    seat = MeshBuilder()
    _solid(seat, colliders, (half, half, 0.025), (0, 0, seat_z - 0.025))
    _solid(seat, colliders, (0.02, half, 0.13), (-half + 0.02, 0, 0.78))
    wood = MeshBuilder()
    for x in (-half + 0.02, half - 0.025):
        for y in (-half + 0.025, half - 0.025):
            _solid(wood, colliders, (0.022, 0.022, (seat_z - 0.05) / 2), (x, y, (seat_z - 0.05) / 2))
    for y in (-half + 0.025, half - 0.025):
        _solid(wood, colliders, (0.022, 0.022, 0.2), (-half + 0.02, y, seat_z + 0.2))
    wood.box((0.015, half - 0.05, 0.03), pos=(-half + 0.02, 0, 0.56))
    return Shape(
        "chair",
        parts=(Part(seat.build()), Part(wood.build(), "wood")),
        colliders=tuple(colliders),
        surfaces=(_inset((0.02, 0), (half - 0.04, half), seat_z),),
    )


@shape("stool")
def stool() -> Shape:
    """Returns a stool: a round padded seat on four splayed legs joined by a ring of rungs, no back."""
    seat_z, radius = 0.62, 0.2
    seat = MeshBuilder().prism(radius, 0.03, pos=(0, 0, seat_z - 0.03), sides=10)
    seat.prism(radius * 0.92, 0.012, pos=(0, 0, seat_z + 0.01), sides=10, radius_top=radius * 0.8)
    wood = MeshBuilder()
    top = seat_z + 0.022  # the cushion's crown
    colliders = [
        Collider("box", (0.15, 0.15, (top - seat_z + 0.06) / 2), pos=(0, 0, (top + seat_z - 0.06) / 2))
    ]
    foot, head = 0.18, 0.12
    for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
        wood.bar(
            (sx * foot * 0.71, sy * foot * 0.71, 0.0),
            (sx * head * 0.71, sy * head * 0.71, seat_z - 0.06),
            0.018,
        )
        colliders.append(
            Collider(
                "box", (0.022, 0.022, (seat_z - 0.06) / 2), pos=(sx * 0.106, sy * 0.106, (seat_z - 0.06) / 2)
            )
        )
    rung = 0.165 * 0.71
    for k, (ax, ay) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1))):
        bx, by = ((1, 1), (1, -1), (-1, -1), (-1, 1))[(k + 1) % 4]
        wood.bar((ax * rung, ay * rung, 0.2), (bx * rung, by * rung, 0.2), 0.012)
    return Shape(
        "stool",
        parts=(Part(seat.build()), Part(wood.build(), "wood")),
        colliders=tuple(colliders),
        surfaces=(Surface((0, 0), (0.03, 0.03), top),),
    )


@shape("book case")
def book_case() -> Shape:
    """Returns a tall book case: a coloured carcass with a dark back, four levels, rows of book spines."""
    hx, hy, height, board = 0.2, 0.45, 1.8, 0.02
    levels = (0.08, 0.5, 0.92, 1.34)  # top of the floor and of each inner board
    inner_top = height - 2 * board
    colliders: list[Collider] = []
    carcass = MeshBuilder()
    for side in (-1, 1):
        _solid(carcass, colliders, (hx, board, height / 2), (0, side * (hy - board), height / 2))
    _solid(carcass, colliders, (hx, hy, board), (0, 0, height - board))
    _solid(carcass, colliders, (hx, hy - 2 * board, levels[0] / 2), (0, 0, levels[0] / 2))
    for z in levels[1:]:
        _solid(carcass, colliders, (hx - 0.01, hy - 2 * board, board / 2), (0.01, 0, z - board / 2))
    back = MeshBuilder()
    _solid(
        back,
        colliders,
        (0.01, hy - 2 * board, (height - levels[0]) / 2),
        (-hx + 0.01, 0, (height + levels[0]) / 2),
    )
    light, spines = MeshBuilder(), MeshBuilder()
    inner_y = hy - 2 * board
    surfaces = []
    for k, z in enumerate(levels):
        ceiling = (levels[k + 1] - board) if k + 1 < len(levels) else inner_top
        clearance = ceiling - z
        side = -1 if k % 2 == 0 else 1  # books alternate sides so the case does not look like one block
        books_end = side * inner_y
        widths = (0.12, 0.1, 0.12)
        heights = (0.82, 0.7, 0.9) if k % 2 == 0 else (0.75, 0.88, 0.68)
        y = books_end
        for j, (w, h) in enumerate(zip(widths, heights, strict=True)):
            centre_y = y - side * w / 2
            book_h = clearance * h
            target = light if j % 2 else spines
            target.box((0.13, w / 2 - 0.004, book_h / 2), pos=(0.0, centre_y, z + book_h / 2))
            y -= side * w
        colliders.append(
            Collider(
                "box",
                (0.13, sum(widths) / 2, clearance * 0.45),
                pos=(0.0, books_end - side * sum(widths) / 2, z + clearance * 0.45),
            )
        )
        free_half_y = (2 * inner_y - sum(widths)) / 2
        surfaces.append(
            _inset(
                (0.01, -side * (inner_y - free_half_y)),
                (hx - 0.02 - 0.01, free_half_y),
                z,
                clearance_m=clearance,
            )
        )
    return Shape(
        "book case",
        parts=(
            Part(carcass.build()),
            Part(back.build(), "dark"),
            Part(spines.build(), "spine"),
            Part(light.build(), "light"),
        ),
        colliders=tuple(colliders),
        surfaces=tuple(surfaces),
    )


@shape("shelf")
def shelf() -> Shape:
    """Returns a low open shelf unit: two coloured boards and a top between side panels, no back, on feet."""
    hx, hy, height, board = 0.2, 0.5, 0.8, 0.025
    colliders: list[Collider] = []
    panels = MeshBuilder()
    for side in (-1, 1):
        _solid(
            panels,
            colliders,
            (hx, board, (height - 0.06) / 2),
            (0, side * (hy - board), 0.06 + (height - 0.06) / 2),
        )
    boards = (0.12, 0.45)
    for z in boards:
        _solid(panels, colliders, (hx, hy - 2 * board, board / 2), (0, 0, z - board / 2))
    _solid(panels, colliders, (hx + 0.01, hy, board / 2), (0, 0, height - board / 2))
    wood = MeshBuilder()
    for x in (-hx + 0.03, hx - 0.03):
        for y in (-hy + 0.03, hy - 0.03):
            _solid(wood, colliders, (0.025, 0.025, 0.03), (x, y, 0.03))
    wood.box((0.01, hy - 2 * board, 0.03), pos=(-hx + 0.01, 0, 0.3))
    free = (hx, hy - 2 * board)
    return Shape(
        "shelf",
        parts=(Part(panels.build()), Part(wood.build(), "wood")),
        colliders=tuple(colliders),
        surfaces=(
            _inset((0, 0), free, boards[0], clearance_m=boards[1] - board - boards[0]),
            _inset((0, 0), free, boards[1], clearance_m=height - board - boards[1]),
            _inset((0, 0), (hx, hy), height),
        ),
    )


@shape("wardrobe")
def wardrobe() -> Shape:
    """Returns a wardrobe: a tall closed cabinet with two doors, two handles and a drawer at the bottom."""
    hx, hy, height = 0.3, 0.5, 2.0
    body = MeshBuilder().box((hx - 0.01, hy, (height - 0.1) / 2), pos=(-0.01, 0, 0.07 + (height - 0.1) / 2))
    body.box((hx, hy + 0.015, 0.03), pos=(0, 0, height - 0.03))
    dark = MeshBuilder().box((hx - 0.02, hy - 0.02, 0.035), pos=(-0.01, 0, 0.035))
    dark.box((0.004, 0.006, 0.78), pos=(hx - 0.02, 0, 1.17))
    dark.box((0.004, hy - 0.02, 0.006), pos=(hx - 0.02, 0, 0.38))
    metal = MeshBuilder()
    for side in (-1, 1):
        metal.box((0.012, 0.01, 0.11), pos=(hx - 0.005, side * 0.045, 1.1))
    metal.box((0.012, 0.1, 0.01), pos=(hx - 0.005, 0, 0.24))
    return Shape(
        "wardrobe",
        parts=(Part(body.build()), Part(dark.build(), "dark"), Part(metal.build(), "metal")),
        colliders=(Collider("box", (hx - 0.01, hy, height / 2), pos=(-0.01, 0, height / 2)),),
    )


@shape("bed")
def bed() -> Shape:
    """Returns a single bed, head at -x: a high headboard, a light mattress and pillow, a coloured blanket."""
    hx, hy = 1.0, 0.6
    colliders: list[Collider] = []
    frame = MeshBuilder()
    _solid(frame, colliders, (hx - 0.04, hy - 0.04, 0.09), (0, 0, 0.24))
    _solid(frame, colliders, (0.04, hy, 0.46), (-hx + 0.04, 0, 0.46))
    _solid(frame, colliders, (0.04, hy, 0.28), (hx - 0.04, 0, 0.28))
    frame.box((0.6, hy - 0.035, 0.09), pos=(0.3, 0, 0.45))  # the blanket hangs over the mattress sides
    colliders.append(Collider("box", (0.6, hy - 0.035, 0.09), pos=(0.3, 0, 0.45)))
    bedding = MeshBuilder().box((hx - 0.08, hy - 0.05, 0.08), pos=(0, 0, 0.41))
    bedding.ellipsoid((0.14, 0.38, 0.06), pos=(-hx + 0.22, 0, 0.52), slices=8, stacks=3)
    colliders.append(Collider("box", (hx - 0.08, hy - 0.05, 0.08), pos=(0, 0, 0.41)))
    legs = MeshBuilder()
    for x in (-hx + 0.12, hx - 0.12):
        for y in (-hy + 0.08, hy - 0.08):
            _solid(legs, colliders, (0.04, 0.04, 0.075), (x, y, 0.075))
    return Shape(
        "bed",
        parts=(Part(frame.build()), Part(bedding.build(), "light"), Part(legs.build(), "wood")),
        colliders=tuple(colliders),
        surfaces=(_inset((0.3, 0), (0.55, hy - 0.05), 0.54),),
    )


@shape("chest")
def chest() -> Shape:
    """Returns an open toy chest: coloured walls with metal bands and lock, the lid standing up at the back."""
    hx, hy, height, wall = 0.25, 0.45, 0.45, 0.025
    colliders: list[Collider] = []
    walls = MeshBuilder()
    _solid(walls, colliders, (hx, hy, 0.03), (0, 0, 0.03))
    for x in (-hx + wall, hx - wall):
        _solid(walls, colliders, (wall, hy, height / 2), (x, 0, height / 2))
    for y in (-hy + wall, hy - wall):
        _solid(walls, colliders, (hx - 2 * wall, wall, height / 2), (0, y, height / 2))
    lid_h = 2 * hx
    _solid(walls, colliders, (0.02, hy, lid_h / 2), (-hx - 0.02, 0, height + lid_h / 2 - 0.03))
    metal = MeshBuilder()
    for y in (-hy + 0.14, hy - 0.14):
        metal.box((0.006, 0.025, height / 2), pos=(hx + 0.002, y, height / 2))
        metal.box((0.006, 0.025, lid_h / 2), pos=(-hx + 0.002, y, height + lid_h / 2 - 0.03))
    metal.box((0.01, 0.04, 0.05), pos=(hx + 0.005, 0, height - 0.06))
    for x in (-hx + wall, hx - wall):
        metal.box((wall + 0.004, hy + 0.004, 0.012), pos=(x, 0, height - 0.008))
    inside = MeshBuilder().box((hx - 2 * wall, hy - 2 * wall, 0.002), pos=(0, 0, 0.061))
    free = (hx - 2 * wall, hy - 2 * wall)
    return Shape(
        "chest",
        parts=(Part(walls.build()), Part(metal.build(), "metal"), Part(inside.build(), "dark")),
        colliders=tuple(colliders),
        surfaces=(_inset((0, 0), free, 0.06, container=True, clearance_m=1.0),),
    )


@shape("dining table")
def dining_table() -> Shape:
    """Returns a dining table: a thick top on four legs, with room underneath."""
    top = MeshBuilder().box((0.45, 0.7, 0.03), pos=(0, 0, 0.72))
    legs = MeshBuilder()
    colliders = [Collider("box", (0.45, 0.7, 0.03), pos=(0, 0, 0.72))]
    for x in (-0.4, 0.4):
        for y in (-0.65, 0.65):
            _solid(legs, colliders, (0.03, 0.03, 0.345), (x, y, 0.345))
    return Shape(
        "dining table",
        parts=(Part(top.build()), Part(legs.build(), "wood")),
        colliders=tuple(colliders),
        surfaces=(Surface((0, 0), (0.3, 0.55), 0.75),),
    )


@shape("storage box")
def storage_box() -> Shape:
    """Returns an open storage box: a floor and four low walls with hand holes, open on top."""
    walls = MeshBuilder()
    colliders: list[Collider] = []
    _solid(walls, colliders, (0.3, 0.3, 0.01), (0, 0, 0.01))
    for x in (-0.28, 0.28):
        _solid(walls, colliders, (0.02, 0.3, 0.15), (x, 0, 0.15))
    for y in (-0.28, 0.28):
        _solid(walls, colliders, (0.26, 0.02, 0.15), (0, y, 0.15))
    dark = MeshBuilder().box((0.26, 0.26, 0.002), pos=(0, 0, 0.021))
    for y in (-0.3, 0.3):
        dark.box((0.08, 0.003, 0.02), pos=(0, y, 0.24))
    for x in (-0.3, 0.3):
        dark.box((0.003, 0.08, 0.02), pos=(x, 0, 0.24))
    return Shape(
        "storage box",
        parts=(Part(walls.build()), Part(dark.build(), "dark")),
        colliders=tuple(colliders),
        surfaces=(_inset((0, 0), (0.26, 0.26), 0.02, container=True),),
    )
