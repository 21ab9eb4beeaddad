"""`playroom bench sim`: simulator throughput, room build time, and overhead over bare MuJoCo.

Every number is measured in the same process over the rooms of seeds 0-9, so ratios compare like with
like on a noisy machine. "Per core": the renderer is pinned to one thread (LP_NUM_THREADS=1 unless set)
and physics is single-threaded, so one process uses one core.
"""

from __future__ import annotations

import os
import platform
import time

import mujoco
import numpy as np

from sim.actions import AvatarAction
from sim.config import SimConfig
from sim.room_spec import ROLES
from sim.sampling import sample_room
from sim.world import Playroom


def random_actions(rng: np.random.Generator, steps: int) -> list[dict[str, AvatarAction]]:
    """Returns a seeded sequence of plausible actions for both avatars (walk, look, sometimes grab)."""
    out = []
    for _ in range(steps):
        step = {}
        for role in ROLES:
            step[role] = AvatarAction(
                move=int(rng.choice(9, p=[0.3, 0.4, 0.05, 0.05, 0.05, 0.05, 0.05, 0.025, 0.025])),
                look=(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.3, 0.3))),
                grab=bool(rng.random() < 0.03),
            )
        out.append(step)
    return out


_FULL = mujoco.mjtState.mjSTATE_INTEGRATION


def _time_env(world: Playroom, actions, trace: list | None = None) -> float:
    data = world.data
    start = time.perf_counter()
    for a in actions:
        world.step(a)
        if trace is not None:  # what the world handed MuJoCo this step (a few microseconds)
            trace.append(
                (data.ctrl.copy(), data.mocap_pos.copy(), data.mocap_quat.copy(), data.eq_active.copy())
            )
    return time.perf_counter() - start


class _Bare:
    """MuJoCo's own calls on a world's compiled model, scene, context and cameras, without the world.

    Per step: `mj_step` x substeps, then per view `mjv_updateScene`, `mjr_render`, `mjr_readPixels`.
    """

    def __init__(self, world: Playroom) -> None:
        self.model, self.data = world.model, world.data
        renderer = world._renderer  # noqa: SLF001 - the very same scene and GL context
        self.scene, self.context = renderer._scene, renderer._context  # noqa: SLF001
        width, height = world.config.view_size
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self.pixels = np.empty((height, width, 3), dtype=np.uint8)
        self.perturb = mujoco.MjvPerturb()
        self.substeps = world.config.substeps
        self.views = []
        for role in ROLES:
            option = mujoco.MjvOption()
            groups = world._view_groups[role]  # noqa: SLF001
            option.geomgroup[:] = [1 if g in groups else 0 for g in range(len(option.geomgroup))]
            camera = mujoco.MjvCamera()
            camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
            camera.fixedcamid = world._cam[role]  # noqa: SLF001
            self.views.append((option, camera))

    def snapshot(self) -> np.ndarray:
        """Returns the full integration state, for replaying a stretch of the world's steps."""
        state = np.empty(mujoco.mj_stateSize(self.model, _FULL))
        mujoco.mj_getState(self.model, self.data, state, _FULL)
        return state

    def time_steps(self, steps: int, render: bool = True, replay=None) -> float:
        """Returns the seconds `steps` bare steps take.

        With `replay` (a state snapshot and per-step (ctrl, mocap_pos, mocap_quat, eq_active) recorded from
        the world), the bare steps redo exactly the world's physics, so the ratio measures only what the
        world adds around MuJoCo.
        """
        model, data, scene, context, rect = self.model, self.data, self.scene, self.context, self.rect
        cat = mujoco.mjtCatBit.mjCAT_ALL
        if replay is not None:
            mujoco.mj_setState(model, data, replay[0], _FULL)
            trace = replay[1]
        start = time.perf_counter()
        for k in range(steps):
            if replay is not None:
                data.ctrl[:], data.mocap_pos[:], data.mocap_quat[:], data.eq_active[:] = trace[k]
            mujoco.mj_step(model, data, nstep=self.substeps)
            if render:
                for option, camera in self.views:
                    mujoco.mjv_updateScene(model, data, option, self.perturb, camera, cat, scene)
                    mujoco.mjr_render(rect, scene, context)
                    mujoco.mjr_readPixels(self.pixels, None, rect, context)
        return time.perf_counter() - start


def run(quick: bool = False, seeds: range = range(10)) -> dict:
    """Runs the benchmark and returns its numbers."""
    os.environ.setdefault("LP_NUM_THREADS", "1")
    steps = 60 if quick else 300
    rng = np.random.default_rng(0)
    both = Playroom(SimConfig())
    one = Playroom(SimConfig(rendered_roles=("solver",)))
    start = time.perf_counter()
    both.reset(sample_room(seeds[0]))  # includes creating the process's GL context
    first_room_ms = (time.perf_counter() - start) * 1e3
    new_room, env_both, env_one, bare_both, physics = [], [], [], [], []
    chunk = 20  # env and bare steps alternate in chunks, so machine noise hits both alike
    for seed in seeds:
        start = time.perf_counter()
        spec = sample_room(seed)
        both.reset(spec)
        new_room.append((time.perf_counter() - start) * 1e3)
        actions = random_actions(rng, steps)
        warmup = random_actions(rng, 10)  # a new render context draws its first frames slowly
        _time_env(both, warmup)
        bare = _Bare(both)
        bare.time_steps(5)
        t_env = t_bare = 0.0
        for k in range(0, steps, chunk):
            snapshot, trace = bare.snapshot(), []
            t_env += _time_env(both, actions[k : k + chunk], trace)
            t_bare += bare.time_steps(len(trace), replay=(snapshot, trace))
        env_both.append(t_env / steps)
        bare_both.append(t_bare / steps)
        physics.append(bare.time_steps(steps, render=False) / steps)
        one.reset(spec)
        _time_env(one, warmup)
        env_one.append(_time_env(one, actions) / steps)
    substeps = both.config.substeps
    result = {
        "steps_per_s_both_views": 1.0 / float(np.mean(env_both)),
        "steps_per_s_one_view": 1.0 / float(np.mean(env_one)),
        "physics_steps_per_s": substeps / float(np.mean(physics)),
        "new_room_ms": float(np.mean(new_room)),
        "new_room_ms_max": float(np.max(new_room)),
        "first_room_ms": first_room_ms,
        "bare_mujoco_ratio": float(np.mean(env_both) / np.mean(bare_both)),
        "bare_steps_per_s_both_views": 1.0 / float(np.mean(bare_both)),
        "env_step_ms": float(np.mean(env_both) * 1e3),
        "seeds": [seeds.start, seeds.stop - 1],
        "steps_per_room": steps,
        "substeps": substeps,
        "view_size": list(both.config.view_size),
        "llvmpipe_threads": os.environ.get("LP_NUM_THREADS"),
        "gl_renderer": _gl_renderer(),
        "mujoco": mujoco.__version__,
        "cpu": platform.processor() or platform.machine(),
    }
    both.close()
    one.close()
    return result


def _gl_renderer() -> str:
    try:
        from OpenGL import GL

        value = GL.glGetString(GL.GL_RENDERER)
        return value.decode() if value else "unknown"
    except Exception:  # noqa: BLE001 - purely informational
        return "unknown"
