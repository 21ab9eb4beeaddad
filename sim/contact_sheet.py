"""A contact sheet of every catalogue type, rendered at the agents' 96x72 (`playroom sim catalogue`)."""

from __future__ import annotations

import math

import numpy as np

from sim.catalogue import FURNITURE, FURNITURE_SIZE_SCALE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.mjcf import f, shape_geoms, vec
from sim.render import RoomRenderer
from sim.shapes import get_shape


def shape_scene(name: str, colour: str, width: int, height: int, yaw_deg: float = 30.0) -> str:
    """Returns MJCF showing one catalogue type on a floor, framed by a camera named "view"."""
    shape = get_shape(name)
    scale = FURNITURE_SIZE_SCALE["medium"] if name in FURNITURE else 1.0
    assets: dict[str, str] = {}
    geoms = shape_geoms(shape, scale, colour, assets, collide="0 0", mass=False)
    half = shape.half_extents * scale
    radius = float(max(np.linalg.norm(half[:2]), half[2] / 2, 0.08))
    # Stand back so the whole shape fits a 60-degree view, looking slightly down at its middle.
    dist = 1.9 * radius / math.tan(math.radians(30)) + 0.1
    pitch = math.radians(25)
    target = np.array([0.0, 0.0, half[2] / 2])
    eye = target + dist * np.array([math.cos(pitch), 0.0, math.sin(pitch)])
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    yaw = math.radians(yaw_deg)
    return (
        "<mujoco><compiler angle='radian'/><visual>"
        f'<global offwidth="{width}" offheight="{height}"/>'
        '<quality shadowsize="0" offsamples="0" numslices="8" numstacks="4" numquads="1"/>'
        '<headlight ambient="0.45 0.45 0.45" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/></visual>'
        f"<asset>{''.join(assets.values())}</asset><worldbody>"
        '<light directional="true" pos="0 0 5" dir="0.3 0.2 -1" diffuse="0.35 0.35 0.35" castshadow="false"/>'
        '<geom type="box" size="5 5 0.05" pos="0 0 -0.05" rgba="0.74 0.68 0.6 1"/>'
        f'<body quat="{vec((math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)))}">{geoms}</body>'
        f'<camera name="view" pos="{vec(eye)}" xyaxes="{vec((*right, *up))}" fovy="{f(60)}"/>'
        "</worldbody></mujoco>"
    )


def render_shape(name: str, colour: str = "red", width: int = 96, height: int = 72, yaw_deg: float = 30.0) -> np.ndarray:
    """Returns a (height, width, 3) uint8 image of one catalogue type."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(shape_scene(name, colour, width, height, yaw_deg))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = RoomRenderer(model)
    try:
        return renderer.render(data, 0, width, height, groups=(0, 1))
    finally:
        renderer.close()


def contact_sheet(width: int = 96, height: int = 72, columns: int = 6, label: bool = True) -> np.ndarray:
    """Returns an image of every small object and furniture type, each in a different colour."""
    import cv2

    names = list(SMALL_OBJECTS) + list(FURNITURE)
    label_h = 14 if label else 0
    rows = math.ceil(len(names) / columns)
    sheet = np.full((rows * (height + label_h), columns * width, 3), 255, dtype=np.uint8)
    for k, name in enumerate(names):
        r, c = divmod(k, columns)
        tile = render_shape(name, OBJECT_COLOURS[k % len(OBJECT_COLOURS)], width, height)
        y, x = r * (height + label_h), c * width
        sheet[y : y + height, x : x + width] = tile
        if label:
            cv2.putText(sheet, name, (x + 2, y + height + 10), cv2.FONT_HERSHEY_PLAIN, 0.7, (0, 0, 0), 1, cv2.LINE_AA)
    return sheet


def save_contact_sheet(path: str, scale: int = 1) -> str:
    """Writes the contact sheet as a PNG (optionally upscaled for people) and returns the path."""
    import cv2

    sheet = contact_sheet()
    if scale > 1:
        sheet = np.repeat(np.repeat(sheet, scale, axis=0), scale, axis=1)
    if not cv2.imwrite(path, sheet[:, :, ::-1]):
        raise OSError(f"could not write {path}")
    return path
