"""Rendering: one GL context for many rooms, identical images from fresh and reused contexts."""

from __future__ import annotations

import mujoco
import numpy as np
from sim_rooms import hand_room

from sim import Playroom, SimConfig
from sim.mjcf import BuildOptions, build_mjcf
from sim.render import RoomRenderer, draw_box_outline, gl_context, project


def test_one_gl_context_serves_many_rooms():
    world = Playroom(SimConfig())
    world.reset(hand_room())
    context = gl_context()
    for seed in range(3):
        world.reset(seed=seed)
    assert gl_context() is context
    world.close()


def test_a_fresh_renderer_draws_the_same_pixels_as_a_reused_one():
    spec = hand_room()
    model = mujoco.MjModel.from_xml_string(build_mjcf(spec, BuildOptions(1 / 240, 96, 72)))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "solver")
    reused = RoomRenderer(model)
    reused.render(data, 0, 96, 72, (0, 1, 2))  # draw something else first
    a = reused.render(data, cam, 96, 72, (0, 1, 2, 4))
    fresh = RoomRenderer(model)
    b = fresh.render(data, cam, 96, 72, (0, 1, 2, 4))
    np.testing.assert_array_equal(a, b)
    assert a.std() > 5  # not a blank frame
    reused.close()
    fresh.close()


def test_projection_puts_a_point_ahead_at_the_image_centre():
    cam_mat = np.array([[0, 0, -1], [-1, 0, 0], [0, 1, 0]], dtype=float).reshape(
        -1
    )  # columns: right, up, back
    uv, in_front = project(
        np.array([[5.0, 0.0, 1.0], [-5.0, 0, 1]]), np.array([0.0, 0, 1]), cam_mat, 60, 96, 72
    )
    np.testing.assert_allclose(uv[0], [48, 36])
    assert in_front.tolist() == [True, False]


def test_box_outline_is_clipped_to_the_image():
    image = np.zeros((72, 96, 3), np.uint8)
    draw_box_outline(image, (-10, 10, 50, 200))
    assert image[10, 0:51].all() and image[10:72, 50].all()
    draw_box_outline(image, (200, 200, 300, 300))  # fully outside: nothing, no error
