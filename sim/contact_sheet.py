"""A contact sheet of every catalogue type, rendered at the agents' 96x72 (`playroom sim catalogue`).

Tiles are rendered at the agents' native 96x72 so the sheet shows what an agent can tell apart; `scale`
only upsamples (nearest neighbour) for people to look at, and draws the labels at that size.
"""

from __future__ import annotations

import math

import numpy as np

from sim.catalogue import FURNITURE, FURNITURE_SIZE_SCALE, OBJECT_COLOURS, SMALL_OBJECTS
from sim.mjcf import CAMERA_FOVY_DEG, EYE_HEIGHT_M, f, shape_geoms, vec
from sim.render import RoomRenderer
from sim.shape_registry import get_shape

FILL = 0.9
"""Fraction of the tile's width or height the framed shape spans (whichever binds first)."""
PITCH_DEG = 30.0
"""How far the framing camera looks down."""
FRAMING_FOVY_DEG = 30.0
"""Vertical field of view of the framing camera: narrower than the agents' 60 degrees, so that a close-up
shows a shape's proportions rather than wide-angle distortion."""


def _look_at(eye: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Returns the camera's (right, up, forward) unit vectors looking from `eye` at `target`."""
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return right, np.cross(right, forward), forward


def _framing_eye(points: np.ndarray, aspect: float) -> tuple[np.ndarray, np.ndarray]:
    """Returns (eye, target) so that `points` (N, 3) fill FILL of the framing view from PITCH_DEG above."""
    pitch = math.radians(PITCH_DEG)
    back = np.array([math.cos(pitch), 0.0, math.sin(pitch)])  # from the target towards the eye
    tan_v = math.tan(math.radians(FRAMING_FOVY_DEG / 2)) * FILL
    tan_h = tan_v * aspect
    target = (points.min(axis=0) + points.max(axis=0)) / 2
    for _ in range(4):  # re-centre on what the camera actually sees, then refit the distance
        right, up, forward = _look_at(target + back, target)

        def spans(distance: float, target=target, right=right, up=up, forward=forward):
            rel = points - (target + back * distance)  # (N, 3)
            depth = rel @ forward
            return (rel @ right) / depth, (rel @ up) / depth

        lo, hi = 0.05, 50.0
        for _ in range(40):
            mid = (lo + hi) / 2
            x, y = spans(mid)
            fits = (
                np.all(np.abs(x) <= tan_h)
                and np.all(np.abs(y) <= tan_v)
                and np.all((points - (target + back * mid)) @ forward > 0.02)
            )
            lo, hi = (lo, mid) if fits else (mid, hi)
        distance = hi
        x, y = spans(distance)
        target = target + (right * (x.max() + x.min()) / 2 + up * (y.max() + y.min()) / 2) * distance
    return target + back * distance, target


def shape_scene(
    name: str, colour: str, width: int, height: int, yaw_deg: float = 30.0, distance_m: float | None = None
) -> str:
    """Returns MJCF showing one catalogue type on a floor, seen by a camera named "view".

    With `distance_m` None the camera frames the shape to fill the image; otherwise it stands where an
    agent would, `distance_m` away horizontally at the agents' eye height, looking at the shape's middle.
    """
    shape = get_shape(name)
    scale = FURNITURE_SIZE_SCALE["medium"] if name in FURNITURE else 1.0
    assets: dict[str, str] = {}
    geoms = shape_geoms(shape, scale, colour, assets, collide="0 0", mass=False)
    yaw = math.radians(yaw_deg)
    turn = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    points = np.concatenate([p.mesh.vertices for p in shape.parts]) * scale @ turn.T  # (N, 3)
    if distance_m is None:
        eye, target = _framing_eye(points, width / height)
        fovy_deg = FRAMING_FOVY_DEG
    else:
        target = np.array([0.0, 0.0, shape.height_m * scale / 2])
        eye = np.array([distance_m, 0.0, EYE_HEIGHT_M])
        fovy_deg = CAMERA_FOVY_DEG
    right, up, _ = _look_at(eye, target)
    return (
        # MuJoCo scales znear by the model's extent: pin it, or a close-up camera clips a small object.
        "<mujoco><compiler angle='radian'/><statistic extent='1' center='0 0 0'/><visual>"
        f'<global offwidth="{width}" offheight="{height}"/>'
        '<quality shadowsize="0" offsamples="0" numslices="8" numstacks="4" numquads="1"/>'
        '<headlight ambient="0.45 0.45 0.45" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>'
        '<map znear="0.01" zfar="60"/></visual>'
        f"<asset>{''.join(assets.values())}</asset><worldbody>"
        '<light directional="true" pos="0 0 5" dir="0.3 0.2 -1" diffuse="0.35 0.35 0.35" castshadow="false"/>'
        '<geom type="box" size="40 40 0.05" pos="0 0 -0.05" rgba="0.74 0.68 0.6 1"/>'
        f'<body quat="{vec((math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)))}">{geoms}</body>'
        f'<camera name="view" pos="{vec(eye)}" xyaxes="{vec((*right, *up))}" fovy="{f(fovy_deg)}"/>'
        "</worldbody></mujoco>"
    )


def render_shape(
    name: str,
    colour: str = "red",
    width: int = 96,
    height: int = 72,
    yaw_deg: float = 30.0,
    distance_m: float | None = None,
) -> np.ndarray:
    """Returns a (height, width, 3) uint8 image of one catalogue type (framed, or seen from `distance_m`)."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(shape_scene(name, colour, width, height, yaw_deg, distance_m))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = RoomRenderer(model)
    try:
        return renderer.render(data, 0, width, height, groups=(0, 1))
    finally:
        renderer.close()


def upscale(image: np.ndarray, scale: int) -> np.ndarray:
    """Returns `image` enlarged `scale` times by nearest neighbour (each pixel becomes a scale x scale block)."""
    if scale < 1:
        raise ValueError(f"scale: {scale}; must be a positive integer")
    return np.repeat(np.repeat(image, scale, axis=0), scale, axis=1)


def contact_sheet(
    width: int = 96, height: int = 72, columns: int = 6, label: bool = True, scale: int = 1
) -> np.ndarray:
    """Returns an image of every small object and furniture type, each in a different colour.

    Tiles are rendered at width x height and then upsampled `scale` times; labels are drawn after that.
    """
    import cv2

    names = list(SMALL_OBJECTS) + list(FURNITURE)
    tile_w, tile_h = width * scale, height * scale
    label_h = 14 * scale if label else 0
    rows = math.ceil(len(names) / columns)
    sheet = np.full((rows * (tile_h + label_h), columns * tile_w, 3), 255, dtype=np.uint8)
    for k, name in enumerate(names):
        r, c = divmod(k, columns)
        tile = render_shape(name, OBJECT_COLOURS[k % len(OBJECT_COLOURS)], width, height)
        y, x = r * (tile_h + label_h), c * tile_w
        sheet[y : y + tile_h, x : x + tile_w] = upscale(tile, scale)
        if label:
            font = 0.7 * scale if scale < 3 else 0.45 * scale
            cv2.putText(
                sheet,
                name,
                (x + 2 * scale, y + tile_h + 10 * scale),
                cv2.FONT_HERSHEY_PLAIN,
                font,
                (0, 0, 0),
                max(1, scale // 2),
                cv2.LINE_AA,
            )
    return sheet


def save_contact_sheet(path: str, scale: int = 1) -> str:
    """Writes the contact sheet as a PNG (tiles upsampled `scale` times for people) and returns the path."""
    import cv2

    sheet = contact_sheet(scale=scale)
    if not cv2.imwrite(path, sheet[:, :, ::-1]):
        raise OSError(f"could not write {path}")
    return path
