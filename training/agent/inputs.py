"""The agent's per-step inputs and action targets as tensors, and the rules that build them from play.

One rule for training and acting, so that a trained agent sees at play time what it saw in its data:

- Text buffers (paper, "Perception and Language": "Language input is buffered so that all past tokens up
  to a buffer length are observed at once"): the other player's text input holds the last 16 words heard
  in the episode, oldest first, padded with PAD at the end (`TextBuffer`).
- Log-step features (after appendix "Miscellaneous Features"): for the look, key (move and grab) and
  language decisions, log(1 + steps since that decision last acted), counted from the episode start
  (`steps_since_op`). The appendix counts steps since the last non-no-op target and since the agent last
  decided to act, the latter as log(steps); one counter per decision and the 1 + are ours.
- `spoke`: whether the agent has emitted a word earlier in the episode (appendix "Language Policy": a bit
  for "whether the agent had already acted in the episode", read as spoken).

Layout is batch-major: every tensor is (B, T, ...), as the trainer stacks (T, ...) unrolls.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

PAD_ID = 0
"""`sim.language.PAD_ID` (checked by a test)."""


class AgentInputs(NamedTuple):
    """One batch of observation steps, (B, T, ...)."""

    rgb: torch.Tensor
    """uint8 (B, T, H, W, 3): first-person view."""
    prompt: torch.Tensor
    """int64 (B, T, 16): the prompt's ids (all PAD for the solver: the paper's role signal)."""
    other: torch.Tensor
    """int64 (B, T, 16): the other player's text buffer."""
    prev_word: torch.Tensor
    """int64 (B, T): the word the agent emitted on the previous step (PAD if none)."""
    step_features: torch.Tensor
    """float32 (B, T, 3): log(1 + steps since the last look, key and language op)."""
    spoke: torch.Tensor
    """bool (B, T): the agent emitted a word earlier in this episode."""
    first: torch.Tensor
    """bool (B, T): an episode begins here; the memory is reset before this step."""


class AgentActions(NamedTuple):
    """Actions of a batch of steps, (B, T, ...): the BC targets, or what the policy sampled."""

    look_op: torch.Tensor
    """bool (B, T): the look is not a no-op."""
    look: torch.Tensor
    """float32 (B, T, 2): (dx, dy) in [-1, 1] (zero when look_op is False)."""
    key_op: torch.Tensor
    """bool (B, T): a key (move or grab) is pressed."""
    move: torch.Tensor
    """int64 (B, T): index into `sim.MOVES` (0 = none)."""
    grab: torch.Tensor
    """bool (B, T): grab toggle."""
    lang_op: torch.Tensor
    """bool (B, T): a word is emitted."""
    word: torch.Tensor
    """int64 (B, T): the emitted word (PAD when lang_op is False)."""


def actions_from_arrays(move, look, grab, word) -> AgentActions:
    """Returns targets from recorded arrays (B, T) / (B, T, 2): ops are "anything but the null action"."""
    move = torch.as_tensor(np.asarray(move), dtype=torch.int64)
    look = torch.as_tensor(np.asarray(look), dtype=torch.float32)
    grab = torch.as_tensor(np.asarray(grab), dtype=torch.bool)
    word = torch.as_tensor(np.asarray(word), dtype=torch.int64)
    return AgentActions(
        look_op=(look != 0).any(-1),
        look=look,
        key_op=(move != 0) | grab,
        move=move,
        grab=grab,
        lang_op=word != PAD_ID,
        word=word,
    )


def steps_since_op(ops: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Returns, per step, how many steps ago the decision last acted (0 at an episode's first step).

    `ops` bool (T,) or (T, K); `first` bool (T,). The count at step t looks only at steps before t.
    """
    ops, first = np.asarray(ops, bool), np.asarray(first, bool)
    counts = np.zeros(ops.shape, np.int64)
    running = np.zeros(ops.shape[1:], np.int64)
    for t in range(len(ops)):
        if first[t]:
            running = np.zeros_like(running)
        counts[t] = running
        running = np.where(ops[t], 0, running + 1)
    return counts


def log_step_features(counts) -> np.ndarray:
    """Returns log(1 + counts) as float32: the no-op policies' step features."""
    return np.log1p(np.asarray(counts, np.float64)).astype(np.float32)


class TextBuffer:
    """The last `length` words heard in an episode, oldest first, PAD-padded at the end."""

    def __init__(self, length: int = 16) -> None:
        self.length = length
        self.ids: list[int] = []

    def clear(self) -> None:
        """Forgets everything heard (a new episode)."""
        self.ids = []

    def extend(self, ids) -> None:
        """Appends the non-PAD ids of one utterance, dropping the oldest beyond `length`."""
        self.ids = (self.ids + [int(i) for i in np.asarray(ids).ravel() if int(i) != PAD_ID])[-self.length :]

    def array(self) -> np.ndarray:
        """Returns the buffer as int64 (length,)."""
        out = np.full(self.length, PAD_ID, np.int64)
        out[: len(self.ids)] = self.ids
        return out
