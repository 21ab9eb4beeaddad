"""Headless rendering of a room's cameras into NumPy images.

One OpenGL context per process (creating one costs ~90 ms under EGL on Mesa's software rasterizer), one
`MjrContext` per compiled room (~3 ms: MuJoCo uploads the room's meshes into it), and one `MjvScene`
reused for every camera. `mujoco.Renderer` would make a new GL context per room.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np

_GL_CONTEXT = None


def gl_context():
    """Returns the process-wide OpenGL context, made current (created on first use).

    The backend follows MUJOCO_GL (default "egl"), chosen here rather than when `mujoco` was imported, so
    a program that imported mujoco before setting MUJOCO_GL still renders headless.
    """
    global _GL_CONTEXT
    if _GL_CONTEXT is None:
        backend = os.environ.get("MUJOCO_GL", "egl").lower().strip() or "egl"
        try:
            if backend == "egl":
                from mujoco.egl import GLContext
            elif backend == "osmesa":
                from mujoco.osmesa import GLContext
            elif backend == "glfw":
                from mujoco.glfw import GLContext
            else:
                raise ValueError(f"MUJOCO_GL={backend!r}; allowed for Playroom: egl (default), osmesa, glfw")
            # MuJoCo renders into its own offscreen framebuffer; the context's surface size is unused.
            _GL_CONTEXT = GLContext(64, 64)
        except (ImportError, RuntimeError, OSError) as exc:
            raise RuntimeError(
                f"no OpenGL for MUJOCO_GL={backend!r} ({exc}); install Mesa's EGL "
                "(Debian: libegl1 libgl1-mesa-dri) or set MUJOCO_GL=osmesa"
            ) from exc
    _GL_CONTEXT.make_current()
    return _GL_CONTEXT


class RoomRenderer:
    """Renders any camera of one compiled model at any size up to the model's offscreen buffer."""

    def __init__(self, model: mujoco.MjModel, max_geom: int = 2000) -> None:
        gl_context()
        self._model = model
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=max_geom)
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._perturb = mujoco.MjvPerturb()
        self._options: dict[tuple[int, ...], mujoco.MjvOption] = {}
        self._buffers: dict[tuple[int, int], tuple[mujoco.MjrRect, np.ndarray]] = {}

    def render(
        self,
        data: mujoco.MjData,
        camera_id: int,
        width: int,
        height: int,
        groups: tuple[int, ...],
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Returns the (height, width, 3) uint8 image of a camera drawing only the given geom groups."""
        if width > self._model.vis.global_.offwidth or height > self._model.vis.global_.offheight:
            raise ValueError(
                f"view size {width}x{height} exceeds the model's offscreen buffer "
                f"{self._model.vis.global_.offwidth}x{self._model.vis.global_.offheight}; "
                "raise SimConfig.viewer_size before building the room"
            )
        option = self._options.get(groups)
        if option is None:
            option = mujoco.MjvOption()
            option.geomgroup[:] = [1 if g in groups else 0 for g in range(len(option.geomgroup))]
            self._options[groups] = option
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(
            self._model, data, option, self._perturb, self._camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        # Several rooms may live in one process: bind this room's framebuffer before drawing. (The
        # process-wide GL context was made current when the renderer was created.)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        cached = self._buffers.get((width, height))
        if cached is None:
            cached = (mujoco.MjrRect(0, 0, width, height), np.empty((height, width, 3), dtype=np.uint8))
            self._buffers[(width, height)] = cached
        rect, buffer = cached
        mujoco.mjr_render(rect, self._scene, self._context)
        mujoco.mjr_readPixels(buffer, None, rect, self._context)
        # OpenGL's rows run bottom-up.
        if out is None:
            return buffer[::-1].copy()
        np.copyto(out, buffer[::-1])
        return out

    def close(self) -> None:
        """Frees the GL resources of this room."""
        if self._context is not None:
            gl_context()
            self._context.free()
            self._context = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown may already have torn GL down
            pass


def project(
    points_world: np.ndarray,
    cam_pos: np.ndarray,
    cam_mat: np.ndarray,
    fovy_deg: float,
    width: int,
    height: int,
):
    """Returns pixel coordinates (N, 2) and a mask of points in front of the camera, for (N, 3) points."""
    rel = (points_world - cam_pos) @ cam_mat.reshape(3, 3)  # (N, 3) in camera axes: x right, y up, z back
    depth = -rel[:, 2]
    in_front = depth > 1e-3
    focal = (height / 2) / np.tan(np.radians(fovy_deg) / 2)
    safe = np.where(in_front, depth, 1.0)
    u = width / 2 + focal * rel[:, 0] / safe
    v = height / 2 - focal * rel[:, 1] / safe
    return np.stack([u, v], axis=1), in_front


def draw_box_outline(image: np.ndarray, box: tuple[int, int, int, int], rgb=(255, 255, 255)) -> None:
    """Draws a 1-pixel rectangle outline (x0, y0, x1, y1 inclusive) into an image, clipped to it."""
    h, w = image.shape[:2]
    x0, y0, x1, y1 = box
    cx0, cx1 = max(x0, 0), min(x1, w - 1)
    cy0, cy1 = max(y0, 0), min(y1, h - 1)
    if cx0 > cx1 or cy0 > cy1:
        return
    if 0 <= y0 < h:
        image[y0, cx0 : cx1 + 1] = rgb
    if 0 <= y1 < h:
        image[y1, cx0 : cx1 + 1] = rgb
    if 0 <= x0 < w:
        image[cy0 : cy1 + 1, x0] = rgb
    if 0 <= x1 < w:
        image[cy0 : cy1 + 1, x1] = rgb
