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


def _time_env(world: Playroom, actions) -> float:
    start = time.perf_counter()
    for a in actions:
        world.step(a)
    return time.perf_counter() - start


def _time_bare(world: Playroom, steps: int) -> tuple[float, float]:
    """Returns (seconds for physics + both renders, seconds for physics alone) over `steps` steps.

    Bare means MuJoCo's own calls on the world's compiled model, scene, context and cameras:
    `mj_step` x substeps, then per view `mjv_updateScene`, `mjr_render` and `mjr_readPixels`.
    """
    model, data, renderer = world.model, world.data, world._renderer  # noqa: SLF001 - same model and cameras
    width, height = world.config.view_size
    rect = mujoco.MjrRect(0, 0, width, height)
    pixels = np.empty((height, width, 3), dtype=np.uint8)
    views = []
    for role in ROLES:
        option = mujoco.MjvOption()
        groups = world._view_groups[role]  # noqa: SLF001
        option.geomgroup[:] = [1 if g in groups else 0 for g in range(len(option.geomgroup))]
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        camera.fixedcamid = world._cam[role]  # noqa: SLF001
        views.append((option, camera))
    scene, context, perturb = renderer._scene, renderer._context, mujoco.MjvPerturb()  # noqa: SLF001
    substeps, cat = world.config.substeps, mujoco.mjtCatBit.mjCAT_ALL
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data, nstep=substeps)
        for option, camera in views:
            mujoco.mjv_updateScene(model, data, option, perturb, camera, cat, scene)
            mujoco.mjr_render(rect, scene, context)
            mujoco.mjr_readPixels(pixels, None, rect, context)
    both = time.perf_counter() - start
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data, nstep=substeps)
    return both, time.perf_counter() - start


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
    for seed in seeds:
        start = time.perf_counter()
        spec = sample_room(seed)
        both.reset(spec)
        new_room.append((time.perf_counter() - start) * 1e3)
        actions = random_actions(rng, steps)
        env_both.append(_time_env(both, actions) / steps)
        one.reset(spec)
        env_one.append(_time_env(one, actions) / steps)
        both.reset(spec)
        b, p = _time_bare(both, steps)
        bare_both.append(b / steps)
        physics.append(p / steps)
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
