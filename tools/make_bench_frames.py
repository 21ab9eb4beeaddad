"""Regenerates recordings/data/sim_frames.npz: real 96x72 renders the recordings benchmark encodes.

`recordings` may not import the simulator, so its benchmark reads these frames instead of rendering.
Run from the repository root: `.venv/bin/python tools/make_bench_frames.py`.
"""

from __future__ import annotations

import numpy as np

from sim import Playroom, SimConfig, sample_room
from sim.bench import random_actions

ROOMS, STEPS = 4, 120


def main() -> None:
    """Plays a few rooms with seeded random actions and saves both avatars' first-person frames."""
    world = Playroom(SimConfig())
    frames = {"setter": [], "solver": []}
    for seed in range(ROOMS):
        world.reset(sample_room(seed))
        for action in random_actions(np.random.default_rng(seed), STEPS):
            obs = world.step(action)
            for role in frames:
                frames[role].append(obs[role].rgb.copy())
    np.savez_compressed("recordings/data/sim_frames.npz", **{k: np.stack(v) for k, v in frames.items()})
    print(f"wrote recordings/data/sim_frames.npz: {ROOMS} rooms x {STEPS} steps x 2 cameras")


if __name__ == "__main__":
    main()
