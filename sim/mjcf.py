"""Turns a `RoomSpec` into MJCF text: the one place that knows how a room becomes a MuJoCo model.

Geom groups (what each camera draws is chosen per render by `sim.render`):
  0 room shell (floor, walls, doors, windows, shelves)   1 furniture and object meshes
  2 ceiling (hidden from the overhead map)              3 collision primitives (never drawn)
  4 setter avatar visuals                                5 solver avatar visuals (hidden from own camera)
Collision bits: floor 8; walls, shelves and furniture 1; small objects 2; avatars 4. Avatars slide above
the floor without touching it; objects touch everything.

Every float is written with `repr`, so the same spec always yields byte-identical MJCF and MuJoCo parses
back exactly the numbers the spec holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

from sim.catalogue import FURNITURE_SIZE_SCALE, SIZE_SCALE, rgb_of
from sim.meshes import MeshBuilder
from sim.room_spec import ROLES, RoomSpec
from sim.sampling import AVATAR_RADIUS_M
from sim.shape_registry import get_shape
from sim.shapes import Shape

GROUP_SHELL, GROUP_MESH, GROUP_CEILING, GROUP_COLLIDER = 0, 1, 2, 3
GROUP_AVATAR = {"setter": 4, "solver": 5}
AVATAR_RGB = {"setter": (0.20, 0.42, 0.95), "solver": (1.00, 0.50, 0.10)}
"""The paper shows a blue setter and an orange solver."""
EYE_HEIGHT_M = 1.2
"""Height of the first-person camera (and the pitch joint) above the floor."""
CAMERA_FORWARD_M = 0.18
"""How far in front of the pitch axis the camera sits (just outside the head)."""
CAMERA_FOVY_DEG = 60.0
AVATAR_MASS_KG = 60.0
WALL_THICKNESS_M = 0.1
FLOOR_RGB = (0.74, 0.68, 0.60)


@dataclass(frozen=True)
class BuildOptions:
    """Model-level settings that are not part of the room itself."""

    timestep_s: float
    """Physics timestep."""
    max_view_width: int
    """Largest image width any camera will render (sizes the offscreen buffer)."""
    max_view_height: int
    """Largest image height any camera will render."""


def f(x: float) -> str:
    """Returns a float as MJCF text that parses back to exactly the same double."""
    return repr(float(x))


def vec(values) -> str:
    """Returns a sequence of floats as space-separated exact MJCF text."""
    return " ".join(f(v) for v in values)


def yaw_quat(yaw_rad: float) -> tuple[float, float, float, float]:
    """Returns the wxyz quaternion of a rotation by `yaw_rad` about +z."""
    return (math.cos(yaw_rad / 2), 0.0, 0.0, math.sin(yaw_rad / 2))


def rgba(rgb, alpha: float = 1.0) -> str:
    """Returns an MJCF rgba attribute value."""
    return vec((*rgb, alpha))


def object_body(i: int) -> str:
    """Returns the body name of small object `i`."""
    return f"object_{i}"


def furniture_body(i: int) -> str:
    """Returns the body name of furniture item `i`."""
    return f"furniture_{i}"


def hold_weld(role: str, i: int) -> str:
    """Returns the name of the weld that holds object `i` in `role`'s hand."""
    return f"{role}_holds_{i}"


def build_mjcf(spec: RoomSpec, options: BuildOptions) -> str:
    """Returns the MJCF document of a room."""
    assets: dict[str, str] = {}
    world: list[str] = []
    world += _shell(spec)
    for i, item in enumerate(spec.furniture):
        shape, scale = get_shape(item.type), FURNITURE_SIZE_SCALE[item.size]
        pos = (*item.pos_m, 0.0)
        geoms = shape_geoms(shape, scale, item.colour, assets, collide="1 0", mass=False)
        sight = _sight_site(f"{furniture_body(i)}_centre", shape.height_m * scale * 0.5)
        world.append(
            f'<body name="{furniture_body(i)}" pos="{vec(pos)}" quat="{vec(yaw_quat(item.yaw_rad))}">{geoms}{sight}</body>'
        )
    for i, item in enumerate(spec.objects):
        shape, scale = get_shape(item.type), SIZE_SCALE[item.size]
        geoms = shape_geoms(shape, scale, item.colour, assets, collide="2 15", mass=True)
        height = shape.height_m * scale
        sights = _sight_site(f"{object_body(i)}_centre", 0.5 * height) + _sight_site(
            f"{object_body(i)}_top", 0.95 * height
        )
        world.append(
            f'<body name="{object_body(i)}" pos="{vec(item.pos_m)}" quat="{vec(yaw_quat(item.yaw_rad))}">'
            f'<joint name="{object_body(i)}" type="free" damping="0.002"/>{geoms}{sights}</body>'
        )
    for role in ROLES:
        world.append(_avatar(role, spec.avatars[role].pos_m))
        world.append(f'<body name="{role}_hold" mocap="true"/>')
    cx, cy = spec.size_m[0] / 2, spec.size_m[1] / 2
    # A top-down orthographic map; fovy is the visible height in metres for orthographic cameras.
    world.append(
        f'<camera name="overhead" pos="{vec((cx, cy, spec.height_m + 5.0))}" quat="1 0 0 0" '
        f'projection="orthographic" fovy="{f(max(spec.size_m) + 0.6)}"/>'
    )
    welds = "".join(
        f'<weld name="{hold_weld(role, i)}" body1="{role}_hold" body2="{object_body(i)}" '
        f'relpose="0 0 0 1 0 0 0" active="false" solref="0.04 1"/>'
        for role in ROLES
        for i in range(len(spec.objects))
    )
    actuators = "".join(
        f'<velocity name="{r}_vx" joint="{r}_x" kv="4000" forcerange="-3000 3000"/>'
        f'<velocity name="{r}_vy" joint="{r}_y" kv="4000" forcerange="-3000 3000"/>'
        f'<position name="{r}_yaw" joint="{r}_yaw" kp="3000" dampratio="1"/>'
        f'<position name="{r}_pitch" joint="{r}_pitch" kp="300" dampratio="1"/>'
        for r in ROLES
    )
    asset_xml = "".join(assets.values()) + avatar_assets()
    return (
        '<mujoco model="playroom">'
        '<compiler angle="radian" autolimits="true" inertiafromgeom="true"/>'
        f'<option timestep="{f(options.timestep_s)}" integrator="implicitfast" cone="pyramidal"/>'
        "<visual>"
        f'<global offwidth="{options.max_view_width}" offheight="{options.max_view_height}"/>'
        # Speed on a software rasterizer: no shadows, no MSAA, coarse tessellation (docs/sim.md, "Rendering").
        '<quality shadowsize="0" offsamples="0" numslices="8" numstacks="4" numquads="1"/>'
        '<headlight ambient="0.45 0.45 0.45" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>'
        # Clip planes are in units of the model extent, fixed here at 10 m: near 2 cm, far 60 m.
        '<map znear="0.002" zfar="6"/>'
        "</visual>"
        '<default><geom solref="0.01 1" friction="0.8 0.01 0.001"/></default>'
        f'<statistic extent="10" center="{vec((spec.size_m[0] / 2, spec.size_m[1] / 2, 1.0))}"/>'
        f"<asset>{asset_xml}</asset>"
        '<worldbody><light directional="true" pos="0 0 5" dir="0.3 0.2 -1" diffuse="0.35 0.35 0.35" '
        f'specular="0 0 0" castshadow="false"/>{"".join(world)}</worldbody>'
        f"<equality>{welds}</equality>"
        f"<actuator>{actuators}</actuator>"
        "</mujoco>"
    )


def _shell(spec: RoomSpec) -> list[str]:
    w, d = spec.size_m
    nw, nd = spec.notch_m
    h = spec.height_m
    wall_rgb = rgba(rgb_of(spec.wall_colour))
    out = [
        # The floor is the L itself (two boxes), so the map shows the notch as outside.
        f'<geom name="floor" type="box" size="{vec((w / 2, (d - nd) / 2, 0.05))}" '
        f'pos="{vec((w / 2, (d - nd) / 2, -0.05))}" rgba="{rgba(FLOOR_RGB)}" contype="8" conaffinity="0" '
        f'group="{GROUP_SHELL}"/>',
        f'<geom name="floor_arm" type="box" size="{vec(((w - nw) / 2, nd / 2, 0.05))}" '
        f'pos="{vec(((w - nw) / 2, d - nd / 2, -0.05))}" rgba="{rgba(FLOOR_RGB)}" contype="8" conaffinity="0" '
        f'group="{GROUP_SHELL}"/>',
        f'<geom name="ceiling" type="box" size="{vec((w / 2 + 0.2, d / 2 + 0.2, 0.05))}" '
        f'pos="{vec((w / 2, d / 2, h + 0.05))}" rgba="{rgba(rgb_of(spec.ceiling_colour))}" contype="0" '
        f'conaffinity="0" group="{GROUP_CEILING}"/>',
    ]
    walls = spec.walls()
    for k, ((ax, ay), (bx, by)) in enumerate(walls):
        length = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        nx, ny = -uy, ux
        cx = (ax + bx) / 2 - nx * WALL_THICKNESS_M / 2
        cy = (ay + by) / 2 - ny * WALL_THICKNESS_M / 2
        # Walls overlap at the outer corners; at the notch's inner corner (end of wall 2, start of wall 3)
        # an overhang would poke into the room.
        ext_start = 0.0 if k == 3 else WALL_THICKNESS_M
        ext_end = 0.0 if k == 2 else WALL_THICKNESS_M
        half = (length / 2 + (ext_start + ext_end) / 2, WALL_THICKNESS_M / 2, h / 2)
        shift = (ext_end - ext_start) / 2
        cx, cy = cx + ux * shift, cy + uy * shift
        out.append(
            f'<geom name="wall_{k}" type="box" size="{vec(half)}" pos="{vec((cx, cy, h / 2))}" '
            f'quat="{vec(yaw_quat(math.atan2(uy, ux)))}" rgba="{wall_rgb}" contype="1" conaffinity="0" '
            f'group="{GROUP_SHELL}"/>'
        )
    shelf_index = 0
    for feature in spec.features:
        (ax, ay), (bx, by) = walls[feature.wall]
        length = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        nx, ny = -uy, ux
        quat = vec(yaw_quat(math.atan2(uy, ux)))
        px, py = ax + ux * feature.offset_m, ay + uy * feature.offset_m
        if feature.kind == "shelf":
            depth = feature.depth_m
            centre = (px + nx * depth / 2, py + ny * depth / 2, feature.bottom_m - feature.height_m / 2)
            half = (feature.width_m / 2, depth / 2, feature.height_m / 2)
            out.append(
                f'<geom name="shelf_{shelf_index}" type="box" size="{vec(half)}" pos="{vec(centre)}" '
                f'quat="{quat}" rgba="{rgba(rgb_of("wood"))}" contype="1" conaffinity="0" group="{GROUP_SHELL}"/>'
            )
            shelf_index += 1
            continue
        # Doors and windows are flat panels on the wall surface: landmarks, not obstacles.
        colour = rgb_of("wood") if feature.kind == "door" else rgb_of("glass")
        frame = rgb_of("light")
        z = feature.bottom_m + feature.height_m / 2
        half = (feature.width_m / 2, 0.01, feature.height_m / 2)
        out.append(
            f'<geom name="{feature.kind}_frame_{len(out)}" type="box" size="{vec((half[0] + 0.06, 0.005, half[2] + 0.05))}" '
            f'pos="{vec((px + nx * 0.005, py + ny * 0.005, z))}" quat="{quat}" rgba="{rgba(frame)}" '
            f'contype="0" conaffinity="0" group="{GROUP_SHELL}"/>'
        )
        out.append(
            f'<geom name="{feature.kind}_{len(out)}" type="box" size="{vec(half)}" '
            f'pos="{vec((px + nx * 0.012, py + ny * 0.012, z))}" quat="{quat}" rgba="{rgba(colour)}" '
            f'contype="0" conaffinity="0" group="{GROUP_SHELL}"/>'
        )
        if feature.kind == "door":
            knob = (
                px + ux * feature.width_m * 0.35 + nx * 0.04,
                py + uy * feature.width_m * 0.35 + ny * 0.04,
                1.0,
            )
            out.append(
                f'<geom type="box" size="0.025 0.025 0.025" pos="{vec(knob)}" quat="{quat}" '
                f'rgba="{rgba(rgb_of("metal"))}" contype="0" conaffinity="0" group="{GROUP_SHELL}"/>'
            )
    return out


@cache
def _mesh_text(name: str, part: int) -> tuple[str, str]:
    mesh = get_shape(name).parts[part].mesh
    vertices = " ".join(f"{v:.5g}" for v in mesh.vertices.ravel())
    faces = " ".join(str(int(i)) for i in mesh.faces.ravel())
    return vertices, faces


def _mesh_name(name: str, part: int, scale: float) -> str:
    return f"{name.replace(' ', '_')}_{part}_{scale:g}"


def _sight_site(name: str, z_m: float) -> str:
    # Points the world casts sight lines to (objects in view); group 5 sites are never drawn.
    return f'<site name="{name}" pos="0 0 {f(z_m)}" size="0.01" group="5"/>'


def shape_geoms(
    shape: Shape, scale: float, colour: str, assets: dict[str, str], collide: str, mass: bool
) -> str:
    contype, conaffinity = collide.split()
    out = []
    for k, part in enumerate(shape.parts):
        mesh = _mesh_name(shape.name, k, scale)
        if mesh not in assets:
            vertices, faces = _mesh_text(shape.name, k)
            assets[mesh] = (
                f'<mesh name="{mesh}" vertex="{vertices}" face="{faces}" scale="{vec((scale,) * 3)}"/>'
            )
        rgb = rgb_of(colour if part.colour == "main" else part.colour)
        out.append(
            f'<geom type="mesh" mesh="{mesh}" rgba="{rgba(rgb)}" contype="0" conaffinity="0" '
            f'group="{GROUP_MESH}" mass="0"/>'
        )
    # Spread the shape's mass over its colliders by volume (MuJoCo's density rule), scaled with size^3.
    volume = sum(_volume(c.type, c.size) for c in shape.colliders)
    density = shape.mass_kg / volume if mass else 1000.0
    for c in shape.colliders:
        size = vec(s * scale for s in c.size)
        pos = vec(p * scale for p in c.pos)
        extra = ' condim="6" friction="0.8 0.01 0.002"' if c.type == "sphere" else ""
        out.append(
            f'<geom type="{c.type}" size="{size}" pos="{pos}" euler="{vec(math.radians(a) for a in c.euler_deg)}" '
            f'rgba="1 0 1 0.3" contype="{contype}" conaffinity="{conaffinity}" group="{GROUP_COLLIDER}" '
            f'density="{f(density)}"{extra}/>'
        )
    return "".join(out)


def _volume(type_: str, size) -> float:
    if type_ == "box":
        return 8 * size[0] * size[1] * size[2]
    if type_ == "sphere":
        return 4 / 3 * math.pi * size[0] ** 3
    if type_ == "ellipsoid":
        return 4 / 3 * math.pi * size[0] * size[1] * size[2]
    if type_ == "cylinder":
        return math.pi * size[0] ** 2 * 2 * size[1]
    return math.pi * size[0] ** 2 * 2 * size[1] + 4 / 3 * math.pi * size[0] ** 3  # capsule


@cache
def _avatar_mesh_text() -> dict[str, tuple[str, str]]:
    body = MeshBuilder().prism(
        AVATAR_RADIUS_M, 0.45, pos=(0, 0, 0.5), sides=10, radius_top=AVATAR_RADIUS_M * 0.8
    )
    body.prism(0.12, 0.06, pos=(0, 0, 1.0), sides=8)  # neck
    head = MeshBuilder().box((0.16, 0.17, 0.13), pos=(0.0, 0, 0.0))
    visor = MeshBuilder().box((0.02, 0.13, 0.04), pos=(0.15, 0, 0.02))
    out = {}
    for name, builder in (("avatar_body", body), ("avatar_head", head), ("avatar_visor", visor)):
        mesh = builder.build()
        out[name] = (
            " ".join(f"{v:.5g}" for v in mesh.vertices.ravel()),
            " ".join(map(str, mesh.faces.ravel())),
        )
    return out


def avatar_assets() -> str:
    return "".join(
        f'<mesh name="{n}" vertex="{v}" face="{fc}"/>' for n, (v, fc) in _avatar_mesh_text().items()
    )


def _avatar(role: str, pos_xy) -> str:
    group = GROUP_AVATAR[role]
    colour = rgba(AVATAR_RGB[role])
    vis = f'contype="0" conaffinity="0" group="{group}" mass="0"'
    # Slide joints run along the world axes because the base body is never rotated at qpos0; the yaw
    # hinge comes after them, so turning never tilts the slide axes.
    return (
        f'<body name="{role}" pos="{vec((*pos_xy, 0.0))}">'
        f'<joint name="{role}_x" type="slide" axis="1 0 0"/>'
        f'<joint name="{role}_y" type="slide" axis="0 1 0"/>'
        f'<joint name="{role}_yaw" type="hinge" axis="0 0 1"/>'
        f'<geom name="{role}_collider" type="cylinder" size="{f(AVATAR_RADIUS_M)} 0.6" pos="0 0 0.63" '
        f'rgba="1 0 1 0.3" contype="4" conaffinity="7" group="{GROUP_COLLIDER}" mass="{f(AVATAR_MASS_KG)}"/>'
        f'<geom type="mesh" mesh="avatar_body" rgba="{colour}" {vis}/>'
        f'<body name="{role}_head" pos="0 0 {f(EYE_HEIGHT_M)}">'
        f'<joint name="{role}_pitch" type="hinge" axis="0 -1 0" range="-1.35 1.35"/>'
        '<inertial pos="0 0 0" mass="3" diaginertia="0.03 0.03 0.03"/>'
        f'<geom type="mesh" mesh="avatar_head" rgba="{colour}" {vis}/>'
        f'<geom type="mesh" mesh="avatar_visor" rgba="{rgba(rgb_of("dark"))}" {vis}/>'
        f'<camera name="{role}" pos="{f(CAMERA_FORWARD_M)} 0 0" xyaxes="0 -1 0 0 0 1" fovy="{f(CAMERA_FOVY_DEG)}"/>'
        "</body></body>"
    )
