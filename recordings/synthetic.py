"""Synthetic room-like frames and episodes for tests and benchmarks, without the simulator."""

from __future__ import annotations

import json

import numpy as np

from recordings.protocol import ROLES, AvatarState, EpisodeEnd, EpisodeStart, RoleInfo, Step

# The avatar cameras' resolution (see the paper's agent inputs: 96x72 RGB).
FRAME_HEIGHT = 72
FRAME_WIDTH = 96


def room_frames(
    n_frames: int, rng: np.random.Generator, height: int = FRAME_HEIGHT, width: int = FRAME_WIDTH
) -> np.ndarray:
    """Returns frames of flat-shaded boxes over a shaded floor and wall, seen by a slowly panning camera.

    Returns uint8 (n_frames, height, width, 3). Successive frames differ by a sub-pixel-to-pixel pan, as a
    rendered room seen by a walking avatar does, so video codecs see realistic temporal coherence.
    """
    world_w = width * 3
    yy, xx = np.mgrid[0:height, 0:world_w].astype(np.float32)
    horizon = height * rng.uniform(0.35, 0.5)
    wall_rgb = rng.uniform(120, 220, 3).astype(np.float32)
    floor_rgb = rng.uniform(60, 160, 3).astype(np.float32)
    # Vertical lighting gradients on wall and floor, as a single overhead light gives.
    wall = wall_rgb * (0.75 + 0.25 * (yy / horizon))[..., None]
    floor = floor_rgb * (0.6 + 0.4 * ((yy - horizon) / (height - horizon)))[..., None]
    world = np.where((yy < horizon)[..., None], wall, floor)
    for _ in range(int(rng.integers(6, 12))):
        box_w, box_h = rng.uniform(8, 30), rng.uniform(6, 24)
        x0 = rng.uniform(0, world_w - box_w)
        y1 = rng.uniform(horizon, height)
        y0 = y1 - box_h
        colour = rng.uniform(20, 255, 3).astype(np.float32)
        inside = (xx >= x0) & (xx < x0 + box_w) & (yy >= y0) & (yy < y1)
        # Flat shading with a lit top face and a darker side, like a Lambertian box.
        top = inside & (yy < y0 + box_h * 0.3)
        side = inside & (xx > x0 + box_w * 0.75)
        shade = np.where(top, 1.15, np.where(side, 0.7, 1.0))[..., None]
        world = np.where(inside[..., None], np.clip(colour * shade, 0, 255), world)
    # World-fixed texture (wood grain, plaster), so it moves with the view as rendered textures do.
    grain = (
        _smooth_noise(rng, height, world_w, scale=3) * 14 + _smooth_noise(rng, height, world_w, scale=1) * 5
    )
    world = world + grain[..., None]
    # A spot light's falloff across the room.
    cx = rng.uniform(0, world_w)
    world = world * (0.8 + 0.2 * np.exp(-(((xx - cx) / (world_w * 0.4)) ** 2)))[..., None]
    world = np.clip(world, 0, 255)
    pan_px_per_frame = rng.uniform(0.3, 1.0)
    frames = np.empty((n_frames, height, width, 3), np.uint8)  # (N, H, W, 3)
    span = world_w - width - 1
    for i in range(n_frames):
        # Ping-pong pan with linear interpolation between columns: sub-pixel motion like a rendered camera.
        offset = (i * pan_px_per_frame) % (2 * span)
        offset = offset if offset < span else 2 * span - offset
        lo = int(offset)
        frac = offset - lo
        view = world[:, lo : lo + width] * (1 - frac) + world[:, lo + 1 : lo + 1 + width] * frac
        frames[i] = np.rint(view).astype(np.uint8)
    return frames


def rendered_frames(n_frames: int, rng: np.random.Generator, camera: str = "solver") -> np.ndarray:
    """Returns n_frames real simulator renders (from package data), from a random start, ping-ponging.

    `recordings` may not import the simulator; tools/make_bench_frames.py regenerates the file. Returns
    uint8 (n_frames, 72, 96, 3).
    """
    from importlib import resources

    with resources.files("recordings").joinpath("data/sim_frames.npz").open("rb") as f:
        source = np.load(f)[camera]
    cycle = np.concatenate([source, source[::-1]])
    start = int(rng.integers(len(cycle)))
    return cycle[(start + np.arange(n_frames)) % len(cycle)]


def _smooth_noise(rng: np.random.Generator, height: int, width: int, scale: int) -> np.ndarray:
    """Returns zero-mean noise (height, width) smoothed over about `scale` pixels."""
    coarse = rng.standard_normal((height // scale + 2, width // scale + 2)).astype(np.float32)
    fine = np.repeat(np.repeat(coarse, scale, axis=0), scale, axis=1)[:height, :width]
    if scale > 1:
        kernel = np.ones(scale, np.float32) / scale
        fine = np.apply_along_axis(lambda r: np.convolve(r, kernel, mode="same"), 1, fine)
        fine = np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="same"), 0, fine)
    return fine


def synthetic_episode(
    session_id: str,
    episode_id: int,
    num_steps: int,
    seed: int,
    cameras: tuple[str, ...] = ("setter", "solver"),
    nq: int = 23,
    nv: int = 21,
    frames_from: str = "synthetic",
) -> tuple[EpisodeStart, list[Step], EpisodeEnd]:
    """Returns a seeded episode of room frames, random actions with no-op runs, and two utterances.

    `frames_from`: "synthetic" (procedural room-like frames with texture noise) or "rendered" (real
    simulator renders shipped as package data).
    """
    if frames_from not in ("synthetic", "rendered"):
        raise ValueError(f"frames_from: {frames_from!r}; allowed: synthetic, rendered")
    rng = np.random.default_rng(seed)
    roles = {
        "setter": RoleInfo(kind="scripted", name="synthetic-setter"),
        "solver": RoleInfo(kind="policy", name="synthetic-solver", checkpoint_sha256="0" * 64),
    }
    start = EpisodeStart(
        session_id=session_id,
        episode_id=episode_id,
        room_seed=seed,
        roomspec_json=json.dumps({"synthetic": True, "seed": seed}),
        prompt="Ask the other player to lift something.",
        modifier="yellow duck",
        roles=roles,
        nq=nq,
        nv=nv,
        cameras=cameras,
        start_time_unix_s=1.7e9 + episode_id,
        seeds={"scripted": seed + 1},
    )
    if frames_from == "rendered":
        frames = {camera: rendered_frames(num_steps, rng, camera) for camera in cameras}
    else:
        frames = {camera: room_frames(num_steps, rng) for camera in cameras}
    sayings = {1: ("setter", "lift the yellow duck"), num_steps // 2: ("solver", "ok")}
    steps = []
    for t in range(num_steps):
        avatars = {}
        for role in ROLES:
            active = rng.random() < 0.6  # about 40% no-op steps, in runs
            said = sayings.get(t, ("", ""))
            avatars[role] = AvatarState(
                move=int(rng.integers(1, 9)) if active else 0,
                look=rng.uniform(-1, 1, 2).astype(np.float32) if active else np.zeros(2, np.float32),
                grab=bool(active and rng.random() < 0.05),
                say=said[1] if said[0] == role else "",
                held=int(rng.integers(-1, 8)),
                pos_m=rng.uniform(-3, 3, 3).astype(np.float32),
                yaw_rad=float(rng.uniform(-np.pi, np.pi)),
                pitch_rad=float(rng.uniform(-0.5, 0.5)),
                visible=rng.choice(12, size=int(rng.integers(0, 5)), replace=False).astype(np.int16),
            )
        steps.append(
            Step(
                episode_id=episode_id,
                step=t,
                sim_time_s=t / 30.0,
                qpos=rng.standard_normal(nq),
                qvel=rng.standard_normal(nv),
                avatars=avatars,
                task_check="success" if t == num_steps - 1 else "pending",
                frames={camera: frames[camera][t] for camera in cameras},
            )
        )
    end = EpisodeEnd(
        episode_id=episode_id,
        num_steps=num_steps,
        reason="success",
        end_time_unix_s=1.7e9 + episode_id + num_steps / 30.0,
        verdict=True,
        success_step=num_steps - 1,
        task_success=True,
    )
    return start, steps, end
