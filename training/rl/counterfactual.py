"""`playroom eval counterfactual`: rerun the reward model over an episode with an altered instruction.

Paper, section "Agent Behaviour and Discriminator Reward Traces": the discriminator reads the setter's
words with the solver's view, so changing the instruction ("take the *red* robot ...", impossible in that
room) should lower the reward along the episode. `counterfactual_traces` rebuilds the solver's inputs from
a recorded episode twice — as recorded, and with the setter's first utterance replaced — and returns both
per-step reward traces; `plot_traces` draws them into a PNG (OpenCV; matplotlib is not a dependency).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from recordings.reader import EpisodeReader
from recordings.unroll import load_trajectory, smear_words
from sim import language
from training.agent.inputs import PAD_ID, TextBuffer
from training.rl.discriminator import DiscInputs, RewardModel


def solver_inputs(episode: EpisodeReader, instruction: str | None, text_tokens: int = 16):
    """Returns the solver's `DiscInputs` (1, N, ...) and the setter's first utterance as recorded.

    With `instruction`, the setter's first utterance is replaced by it (later ones are kept).
    """
    traj = smear_words(load_trajectory(episode, "solver"))
    heard = list(traj.heard)
    first_said = next((i for i, h in enumerate(heard) if h), None)
    original = heard[first_said] if first_said is not None else ""
    if instruction is not None:
        if first_said is None:
            raise ValueError(f"{episode.path}: the setter never speaks; there is no instruction to alter")
        heard[first_said] = instruction
    buffer, prev, n = TextBuffer(text_tokens), PAD_ID, len(heard)
    other = np.zeros((n, text_tokens), np.int64)
    prev_word = np.zeros(n, np.int64)
    for t in range(n):
        if heard[t]:
            buffer.extend(language.encode(heard[t], language.MAX_WORDS))
        other[t], prev_word[t] = buffer.array(), prev
        word = traj.word[t]
        prev = int(language.encode(word, 1)[0]) if word else PAD_ID
    first = np.zeros(n, bool)
    first[0] = True
    inputs = DiscInputs(
        rgb=torch.from_numpy(traj.frames)[None],
        other=torch.from_numpy(other)[None],
        prev_word=torch.from_numpy(prev_word)[None],
        first=torch.from_numpy(first)[None],
    )
    return inputs, original


def counterfactual_traces(episode_dir: str | Path, instruction: str, reward_model: str | Path) -> dict:
    """Returns the per-step rewards of an episode as recorded and with `instruction` instead."""
    episode = EpisodeReader(episode_dir)
    model = RewardModel.load(reward_model)
    real, original = solver_inputs(episode, None, model.config.text_tokens)
    altered, _ = solver_inputs(episode, instruction, model.config.text_tokens)
    reward = model.rewards(real)[0].tolist()
    counterfactual = model.rewards(altered)[0].tolist()
    return {
        "episode": str(episode_dir),
        "instruction": original,
        "counterfactual_instruction": instruction,
        "steps": len(reward),
        "reward": [round(r, 6) for r in reward],
        "counterfactual_reward": [round(r, 6) for r in counterfactual],
        "mean_reward": float(np.mean(reward)) if reward else 0.0,
        "mean_counterfactual_reward": float(np.mean(counterfactual)) if counterfactual else 0.0,
    }


def plot_traces(traces: dict, path: str | Path, size: tuple[int, int] = (960, 360)) -> Path:
    """Draws both reward traces (blue: as recorded, grey: counterfactual) into a PNG; returns its path."""
    import cv2

    width, height = size
    left, right, top, bottom = 60, 20, 40, 40
    image = np.full((height, width, 3), 255, np.uint8)
    series = [(traces["reward"], (200, 90, 30)), (traces["counterfactual_reward"], (150, 150, 150))]
    values = np.array([v for s, _ in series for v in s] or [0.0])
    lo, hi = float(values.min()), float(values.max())
    hi = hi if hi > lo else lo + 1.0
    n = max(traces["steps"] - 1, 1)

    def point(t: int, v: float) -> tuple[int, int]:
        x = left + (width - left - right) * t / n
        y = height - bottom - (height - top - bottom) * (v - lo) / (hi - lo)
        return int(round(x)), int(round(y))

    cv2.rectangle(image, (left, top), (width - right, height - bottom), (0, 0, 0), 1)
    for values_, colour in series[::-1]:
        pts = np.array([point(t, v) for t, v in enumerate(values_)], np.int32).reshape(-1, 1, 2)
        if len(pts) > 1:
            cv2.polylines(image, [pts], False, colour, 2, cv2.LINE_AA)
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(image, f"{hi:.2f}", (4, top + 5), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(image, f"{lo:.2f}", (4, height - bottom), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(image, "step", (width // 2, height - 12), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(image, f"0 .. {traces['steps'] - 1}", (left, height - 12), font, 0.4, (0, 0, 0), 1)
    legend = [
        (f'"{traces["instruction"]}"', series[0][1]),
        (f'"{traces["counterfactual_instruction"]}"', series[1][1]),
    ]
    for i, (text, colour) in enumerate(legend):
        y = 16 + 16 * i
        cv2.line(image, (left, y - 4), (left + 24, y - 4), colour, 2)
        cv2.putText(image, text[:110], (left + 30, y), font, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), image):
        raise OSError(f"{out}: OpenCV could not write the PNG")
    return out
