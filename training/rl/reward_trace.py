"""`RewardTrace`: a reward model following one live episode step by step (the server's per-step reward).

Paper, section "Agent Behaviour and Discriminator Reward Traces": the discriminator's reward
r_t = -ln(1 - D_t) along an episode shows when the solver does what the setter asked. A server that hosts a
reward model (`playroom serve --reward-model DIR`) keeps one trace per live session and publishes each
step's reward as the viewer's `internals["reward"]` time series.

The trace rebuilds, online, exactly the solver inputs `training.rl.counterfactual.solver_inputs` rebuilds
from a recording: the solver's view, the buffer of the setter's words heard so far, and the solver's previous
word with its utterances smeared one word per step (`recordings.unroll.smear_words`), so the live trace and
a rerun over the recorded episode agree.
"""

from __future__ import annotations

import math

import numpy as np

from sim import language
from training.agent.inputs import PAD_ID, TextBuffer
from training.rl.discriminator import RewardModel, step_inputs


class RewardTrace:
    """One episode's running reward; `reset()` at each episode start, `step(...)` once per step."""

    def __init__(self, model: RewardModel) -> None:
        self.model = model
        self.reset()

    def reset(self) -> None:
        """Starts an episode: empty text buffer, no previous word, an empty temporal buffer."""
        self.heard = TextBuffer(self.model.config.text_tokens)
        self.queue: list[str] = []  # the solver's words still to be smeared, one per step
        self.prev_word = PAD_ID
        self.first = True
        self.state = self.model.initial_state()

    def step(self, rgb: np.ndarray, heard: str = "", said: str = "") -> float:
        """Returns r_t for this step: the solver's view `rgb` (uint8 H x W x 3), what it heard this step and
        what it said this step (its action's `say`)."""
        if heard:
            self.heard.extend(language.encode(heard, language.MAX_WORDS))
        inputs = step_inputs(rgb, self.heard.array(), self.prev_word, self.first)
        reward, self.state = self.model.reward(inputs, self.state)
        self.first = False
        self.queue.extend(said.split())
        word = self.queue.pop(0) if self.queue else ""
        self.prev_word = int(language.encode(word, 1)[0]) if word else PAD_ID
        if not math.isfinite(reward):
            raise FloatingPointError(f"reward model gave a non-finite reward ({reward}) at this step")
        return reward
