"""Synthetic evaluation-model examples for tests: successes bright, failures dark."""

from __future__ import annotations

import numpy as np

from training.evaluation.data import Examples


def synthetic_examples(n: int, frames: int, seed: int, separable: bool = True) -> Examples:
    """Successes show bright frames, failures dark ones (when `separable`); instructions are random."""
    rng = np.random.default_rng(seed)
    label = np.arange(n) % 2 == 0
    base = np.where(label, 170, 60)[:, None, None, None, None] if separable else 110
    pixels = np.clip(base + rng.normal(0, 20, (n, frames, 72, 96, 3)), 0, 255).astype(np.uint8)
    return Examples(
        frames=pixels,
        instruction=rng.integers(2, 500, (n, 16)).astype(np.int32),
        answer=np.where(rng.random((n, 10)) < 0.5, 0, rng.integers(2, 500, (n, 10))).astype(np.int32),
        label=label,
        success_frame=np.where(label, frames - 1, frames).astype(np.int32),
        agent=np.array(["good" if x else "bad" for x in label]),
        source=np.array(["synthetic"] * n),
    )
