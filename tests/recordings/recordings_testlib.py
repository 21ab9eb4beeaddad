"""Shared helpers for the recordings tests."""

import numpy as np

from recordings.protocol import Step


def assert_steps_equal(got: Step, want: Step, frames: bool = True) -> None:
    """Asserts two steps are identical (atol=0), frames included unless `frames` is False."""
    assert got.episode_id == want.episode_id and got.step == want.step
    assert got.sim_time_s == want.sim_time_s and got.task_check == want.task_check
    np.testing.assert_array_equal(got.qpos, want.qpos)
    np.testing.assert_array_equal(got.qvel, want.qvel)
    assert got.qpos.dtype == np.float64 and got.qvel.dtype == np.float64
    for role, a in want.avatars.items():
        b = got.avatars[role]
        assert (b.move, b.grab, b.say, b.held, b.yaw_rad, b.pitch_rad) == (
            a.move,
            a.grab,
            a.say,
            a.held,
            a.yaw_rad,
            a.pitch_rad,
        ), role
        for name in ("look", "pos_m", "visible"):
            np.testing.assert_array_equal(getattr(b, name), getattr(a, name), err_msg=f"{role}.{name}")
            assert getattr(b, name).dtype == getattr(a, name).dtype
    if frames:
        assert set(got.frames) == set(want.frames)
        for camera, frame in want.frames.items():
            np.testing.assert_array_equal(got.frames[camera], frame, err_msg=camera)
