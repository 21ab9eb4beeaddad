"""The GAIL discriminator (the reward model): its network, losses, reward and checkpoints.

Paper, section "Inverse Reinforcement Learning" and appendix "GAIL Discriminator Architecture". It shares
no parameters with the policy (its own ResNet, word embedding and transformers) and sees what the solver
sees: the first-person RGB, the setter's words (the solver's text buffer) and the agent's previous word.

    rgb -> RandAugment (training only) -> ResNet -> visual tokens; other text (16) + previous word (1) -> E
    -> MMT with 2 CLS tokens -> e_t = [CLS1, CLS2, mean-pool] (768 = 3 x 256 in the paper)
    e_t -> two-layer MLP (hidden 256): Language Matching, on demonstrations only
    [e_{t-16}, e_{t-14}, ..., e_{t-2}, e_t] (the 8 previous outputs strided by 2, and e_t) -> linear 256
    -> 2-layer 4-head temporal transformer, relative positions -> mean-pool -> MLP (hidden 256) -> logit D_t
    loss L_LM + alpha L_GAIL, alpha = 0.01; reward r_t = -ln(1 - D_t) = softplus(logit_t)

Its sizes and loss weights are `training.rl.discriminator_config.DiscriminatorConfig` (torch-free), with
which of them are ours where the appendix gives no number.

Appendix "Buffered Memory": on an agent that already acts on every other frame
(`GailTrainConfig.action_repeat`), 16 agent steps back is "32 real time frames or about 1 second of
history". At 30 Hz (`action_repeat: 1`) the same buffer spans half a second.

The buffer never reaches across an episode start, and reaches back across unroll starts within an episode
(`DiscriminatorConfig.carry_history`): an unroll carries the `window - 1` steps before it (`DiscContext`,
the discriminator's inputs there, re-encoded without gradient), as the agent's unrolls carry its LSTM
state; the paper's actors keep the reward model's state "between steps (and reset to initial state at the
start of each episode)" (appendix "Actors"). Storing the inputs rather than the buffered e's keeps the
buffer the current discriminator's, on demonstrations and agent unrolls alike, so neither side's older
slots come from stale weights. The actors compute rewards the same way, once per unroll
(`RewardModel.rewards`), so the reward the agent learns from is the function the reward learner trains;
`RewardModel.reward` steps it one observation at a time for a live viewer, with the full buffer carried
between steps.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from safetensors.torch import load_file, load_model, save_model
from torch import nn

from training.agent.inputs import PAD_ID
from training.agent.modeling import ResNet, TransformerLayer
from training.rl.augment import AugmentConfig, augment
from training.rl.discriminator_config import DiscriminatorConfig

WEIGHTS, CONFIG = "model.safetensors", "config.json"


class DiscInputs(NamedTuple):
    """What the discriminator reads, (B, T, ...): the solver's view of a batch of unrolls."""

    rgb: torch.Tensor
    """uint8 (B, T, H, W, 3)."""
    other: torch.Tensor
    """int64 (B, T, 16): the setter's words heard so far (the solver's text buffer)."""
    prev_word: torch.Tensor
    """int64 (B, T): the solver's word of the previous step (PAD if none)."""
    first: torch.Tensor
    """bool (B, T): an episode begins here (the buffer is cut)."""


class DiscContext(NamedTuple):
    """The C = `window - 1` steps before a batch of unrolls, (B, C, ...), oldest first: what the first steps'
    buffers reach back to within their episode (`DiscriminatorConfig.carry_history`)."""

    rgb: torch.Tensor
    """uint8 (B, C, H, W, 3)."""
    other: torch.Tensor
    """int64 (B, C, 16)."""
    prev_word: torch.Tensor
    """int64 (B, C)."""
    first: torch.Tensor
    """bool (B, C): an episode begins here (nothing before it reaches the unroll)."""
    valid: torch.Tensor
    """bool (B, C): a real step (False before the first recorded step, or before the actor began)."""


CONTEXT_FIELDS = DiscContext._fields


def step_inputs(rgb, other, prev_word: int, first: bool) -> DiscInputs:
    """Returns one observation as (1, 1, ...) `DiscInputs` for `RewardModel.reward`.

    rgb uint8 (H, W, 3): the solver's view; other int (16,): the solver's text buffer of the setter's words
    (a `Policy`'s `heard.array()`); prev_word: the solver's word of the previous step (PAD if none);
    first: the episode's first step.
    """
    return DiscInputs(
        rgb=torch.from_numpy(np.ascontiguousarray(rgb, np.uint8))[None, None],
        other=torch.as_tensor(np.asarray(other, np.int64))[None, None],
        prev_word=torch.tensor([[int(prev_word)]]),
        first=torch.tensor([[bool(first)]]),
    )


class DiscOutput(NamedTuple):
    logit: torch.Tensor
    """float (B, T): logit of D_t, the probability that the sequence is a demonstrator's."""
    embedding: torch.Tensor
    """float (B, T, 3d): e_t."""


class Discriminator(nn.Module):
    """The reward model network; `forward` scores every step of a batch of unrolls."""

    def __init__(self, config: DiscriminatorConfig) -> None:
        super().__init__()
        self.config = config
        encoder, d = config.encoder_config(), config.d_model
        self.resnet = ResNet(encoder)
        self.embedding = nn.Embedding(config.vocab_size, d)
        nn.init.normal_(self.embedding.weight, std=d**-0.5)
        self.cls = nn.Parameter(torch.randn(2, d) * d**-0.5)
        self.layers = nn.ModuleList(TransformerLayer(encoder) for _ in range(config.mmt_layers))
        self.norm = nn.LayerNorm(d)
        self.lm_classifier = nn.Sequential(
            nn.Linear(3 * d, config.lm_hidden), nn.ReLU(), nn.Linear(config.lm_hidden, 1)
        )
        temporal = config.temporal_config()
        self.temporal_in = nn.Linear(3 * d, config.temporal_d)
        self.temporal = nn.ModuleList(TransformerLayer(temporal) for _ in range(config.temporal_layers))
        self.temporal_norm = nn.LayerNorm(config.temporal_d)
        self.head = nn.Sequential(
            nn.Linear(config.temporal_d, config.head_hidden), nn.ReLU(), nn.Linear(config.head_hidden, 1)
        )

    def encode_vision(self, rgb: torch.Tensor) -> torch.Tensor:
        """uint8 (B, T, H, W, 3) -> visual tokens (B, T, V, d)."""
        b, t = rgb.shape[:2]
        tokens = self.resnet(rgb.reshape(b * t, *rgb.shape[2:]))
        return tokens.view(b, t, tokens.shape[1], -1)

    def integrate(self, vision: torch.Tensor, other: torch.Tensor, prev_word: torch.Tensor) -> torch.Tensor:
        """Returns e_t = [CLS1, CLS2, mean-pool] (B, T, 3d) of the MMT over vision and text."""
        b, t, v, d = vision.shape
        text = torch.cat([other, prev_word.unsqueeze(-1)], -1).reshape(b * t, -1)  # (N, 17)
        cls = self.cls.expand(b * t, -1, -1)
        x = torch.cat([vision.reshape(b * t, v, d), self.embedding(text), cls], 1)  # (N, L, d)
        keep = torch.cat(
            [
                text.new_ones(b * t, v, dtype=torch.bool),
                text != PAD_ID,
                text.new_ones(b * t, 2, dtype=torch.bool),
            ],
            1,
        )
        key_bias = torch.zeros(keep.shape, dtype=x.dtype).masked_fill(~keep, float("-inf"))[:, None, None, :]
        for layer in self.layers:
            x = layer(x, key_bias)
        x = self.norm(x)
        weights = keep[:, :-2].to(x.dtype).unsqueeze(-1)
        pooled = (x[:, :-2] * weights).sum(1) / weights.sum(1)  # (N, d)
        return torch.cat([x[:, -2:].reshape(b * t, -1), pooled], -1).view(b, t, 3 * d)

    def score(self, windows: torch.Tensor, present: torch.Tensor) -> torch.Tensor:
        """Returns logits (...,) of D from buffered e's (..., history, 3d) and which slots hold one."""
        lead = windows.shape[:-2]
        x = self.temporal_in(windows.reshape(-1, *windows.shape[-2:]))  # (N, history, d_t)
        keep = present.reshape(-1, present.shape[-1])  # (N, history); the newest slot is always present
        key_bias = torch.zeros(keep.shape, dtype=x.dtype).masked_fill(~keep, float("-inf"))[:, None, None, :]
        for layer in self.temporal:
            x = layer(x, key_bias)
        x = self.temporal_norm(x)
        w = keep.to(x.dtype).unsqueeze(-1)
        pooled = (x * w).sum(1) / w.sum(1)
        return self.head(pooled).squeeze(-1).reshape(lead)

    def forward(
        self, inputs: DiscInputs, vision: torch.Tensor | None = None, context: DiscContext | None = None
    ) -> DiscOutput:
        """Scores every step of (B, T) unrolls; `vision` reuses already encoded visual tokens; `context`, the
        steps before the unrolls, fills their first steps' buffers (encoded without gradient: carried state,
        as the agent's stored LSTM state)."""
        if vision is None:
            vision = self.encode_vision(inputs.rgb)
        e = self.integrate(vision, inputs.other, inputs.prev_word)  # (B, T, 3d)
        config = self.config
        if context is None or context.rgb.shape[1] == 0:
            windows, present = buffer_windows(e, inputs.first, config.history, config.history_stride)
        else:
            with torch.no_grad():
                before = self.integrate(self.encode_vision(context.rgb), context.other, context.prev_word)
            c = before.shape[1]
            windows, present = buffer_windows(
                torch.cat([before, e], 1),  # (B, C + T, 3d)
                torch.cat([context.first, inputs.first], 1),
                config.history,
                config.history_stride,
                valid=torch.cat([context.valid, torch.ones_like(inputs.first)], 1),
            )
            windows, present = windows[:, c:], present[:, c:]
        return DiscOutput(logit=self.score(windows, present), embedding=e)


def buffer_windows(
    e: torch.Tensor, first: torch.Tensor, history: int, stride: int, valid: torch.Tensor | None = None
):
    """Returns each step's buffer (B, T, history, E), oldest first, and bool (B, T, history) present.

    Slot k of step t holds e_{t - stride (history - 1 - k)} when that step lies in the sequence, is valid
    (bool (B, T) `valid`, all when None) and is in t's episode (no `first` after it up to t); other slots
    are zeros and absent.
    """
    b, t_len, _ = e.shape
    steps = torch.arange(t_len)
    episode_start = torch.where(first, steps, torch.zeros_like(steps)).cummax(1).values  # (B, T)
    offsets = stride * torch.arange(history - 1, -1, -1)  # (history,): oldest first
    index = steps[:, None] - offsets[None, :]  # (T, history)
    present = (index[None] >= episode_start[..., None]) & (index[None] >= 0)  # (B, T, history)
    if valid is not None:
        present = present & valid[:, index.clamp(min=0)]
    gathered = e[:, index.clamp(min=0)]  # (B, T, history, E)
    return gathered * present.unsqueeze(-1).to(e.dtype), present


def reward_from_logit(logit: torch.Tensor) -> torch.Tensor:
    """Returns r = -ln(1 - D) with D = sigmoid(logit), written stably as softplus(logit)."""
    return F.softplus(logit)


# ------------------------------------------------------------------------------------------------- losses
class DiscLosses(NamedTuple):
    total: torch.Tensor
    terms: dict[str, torch.Tensor]


def _masked_mean(values: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    mask = mask.to(values.dtype)
    return (values * mask).sum() / mask.sum().clamp(min=1.0)


def discriminator_losses(
    model: Discriminator,
    demo: DiscInputs,
    demo_valid: torch.Tensor,
    agent: DiscInputs,
    agent_valid: torch.Tensor,
    generator: torch.Generator,
    demo_context: DiscContext | None = None,
    agent_context: DiscContext | None = None,
) -> DiscLosses:
    """Returns L_LM + alpha L_GAIL and its terms for a demonstration batch and an agent batch.

    The contexts (the steps before each unroll, `DiscriminatorConfig.carry_history`) fill the first steps'
    buffers; they are augmented as the unrolls are, and carry no gradient.

    L_GAIL (section "Inverse Reinforcement Learning", the state-only form): cross-entropy with demonstration
    solver steps as positives and the agent's as negatives, each side averaged over its valid steps.
    L_LM: the agent's Language Matching loss on the discriminator's MMT output, demonstrations only; decoys
    take the next batch element's text (appendix: "only trained using data from expert trajectories").
    """
    config = model.config
    if config.augment:
        aug = AugmentConfig()
        demo = demo._replace(rgb=augment(demo.rgb, aug, generator))
        agent = agent._replace(rgb=augment(agent.rgb, aug, generator))
        if demo_context is not None and demo_context.rgb.shape[1]:
            demo_context = demo_context._replace(rgb=augment(demo_context.rgb, aug, generator))
        if agent_context is not None and agent_context.rgb.shape[1]:
            agent_context = agent_context._replace(rgb=augment(agent_context.rgb, aug, generator))
    demo_vision = model.encode_vision(demo.rgb)
    demo_out = model(demo, vision=demo_vision, context=demo_context)
    agent_out = model(agent, context=agent_context)
    real = F.binary_cross_entropy_with_logits(
        demo_out.logit, torch.ones_like(demo_out.logit), reduction="none"
    )
    fake = F.binary_cross_entropy_with_logits(
        agent_out.logit, torch.zeros_like(agent_out.logit), reduction="none"
    )
    terms = {"gail": _masked_mean(real, demo_valid) + _masked_mean(fake, agent_valid)}
    terms["d_demo"] = _masked_mean(torch.sigmoid(demo_out.logit.detach()), demo_valid)
    terms["d_agent"] = _masked_mean(torch.sigmoid(agent_out.logit.detach()), agent_valid)
    total = config.gail_weight * terms["gail"]
    if config.lm_weight > 0:
        decoy_text = demo.other.roll(-1, dims=0)
        decoy = model.integrate(demo_vision, decoy_text, demo.prev_word)
        real_lm = model.lm_classifier(demo_out.embedding).squeeze(-1)
        decoy_lm = model.lm_classifier(decoy).squeeze(-1)
        mask = demo_valid & (decoy_text != demo.other).any(-1)
        lm = F.binary_cross_entropy_with_logits(real_lm, torch.ones_like(real_lm), reduction="none")
        lm = lm + F.binary_cross_entropy_with_logits(decoy_lm, torch.zeros_like(decoy_lm), reduction="none")
        terms["lm"] = _masked_mean(0.5 * lm, mask)
        total = total + config.lm_weight * terms["lm"]
    terms["total"] = total
    return DiscLosses(total, terms)


# ----------------------------------------------------------------------------------------- reward model
class RewardState(NamedTuple):
    """What `RewardModel.reward` carries between steps: the last `window` e's of the episode."""

    embeddings: torch.Tensor
    """float (1, n, 3d), n <= window, oldest first."""


class RewardModel:
    """A discriminator used as the reward function (no augmentation, no gradient)."""

    def __init__(self, model: Discriminator) -> None:
        self.model = model.eval()
        self.config = model.config

    @classmethod
    def load(cls, directory: str | Path) -> RewardModel:
        """Returns the reward model of a checkpoint directory (`save_discriminator`)."""
        return cls(load_discriminator(directory))

    @torch.no_grad()
    def rewards(self, inputs: DiscInputs, context: DiscContext | None = None) -> torch.Tensor:
        """Returns float (B, T): r_t for every step of a batch of unrolls; the buffer reaches back into
        `context` (the steps before them), or is cut at the unrolls' starts when it is None."""
        return reward_from_logit(self.model(inputs, context=context).logit)

    def initial_state(self) -> RewardState:
        """Returns the state at an episode's start: an empty buffer."""
        return RewardState(torch.zeros(1, 0, 3 * self.config.d_model))

    @torch.no_grad()
    def reward(self, step_inputs: DiscInputs, state: RewardState) -> tuple[float, RewardState]:
        """Returns one step's reward and the new state; `step_inputs` is (1, 1, ...) for one observation.

        A step with `first` set starts a new episode (the buffer is emptied first).
        """
        if bool(step_inputs.first.reshape(-1)[0]):
            state = self.initial_state()
        vision = self.model.encode_vision(step_inputs.rgb)
        e = self.model.integrate(vision, step_inputs.other, step_inputs.prev_word)  # (1, 1, 3d)
        kept = torch.cat([state.embeddings, e], 1)[:, -self.config.window :]  # (1, n, 3d)
        n, stride, history = kept.shape[1], self.config.history_stride, self.config.history
        index = torch.arange(n - 1 - stride * (history - 1), n, stride)  # oldest first, may be negative
        present = (index >= 0).unsqueeze(0)
        windows = kept[:, index.clamp(min=0)] * present.unsqueeze(-1).to(kept.dtype)
        logit = self.model.score(windows, present)  # (1,)
        return float(reward_from_logit(logit)[0]), RewardState(kept)


def save_discriminator(model: Discriminator, directory: str | Path) -> None:
    """Writes the weights (safetensors) and config (JSON) into `directory`."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    save_model(model, str(out / WEIGHTS))
    (out / CONFIG).write_text(json.dumps(model.config.to_dict(), indent=1, sort_keys=True), encoding="utf-8")


def load_discriminator(directory: str | Path) -> Discriminator:
    """Returns the discriminator saved in `directory` (eval mode)."""
    source = Path(directory)
    for name in (WEIGHTS, CONFIG):
        if not (source / name).is_file():
            raise FileNotFoundError(
                f"{source / name}: missing; a reward-model directory holds {WEIGHTS}, {CONFIG}"
            )
    config = DiscriminatorConfig.from_dict(json.loads((source / CONFIG).read_text(encoding="utf-8")))
    model = Discriminator(config)
    load_model(model, str(source / WEIGHTS))
    return model.eval()


ENCODER_PREFIXES = ("resnet.", "embedding.", "cls", "layers.", "norm.")
"""The discriminator's parameters that have the agent's names and roles: ResNet, word embedding, CLS tokens
and MMT (the paper's discriminator encodes the agent's inputs "with similar encoders (ResNet, text embedder,
and Multi-Modal Transformer)", figure "GAIL Discriminator Architecture")."""


def init_from_policy(model: Discriminator, directory: str | Path) -> list[str]:
    """Copies a policy checkpoint's ResNet, word embedding, CLS tokens and MMT into `model`'s encoder and
    returns the names copied; the language-matching head, temporal transformer and D head keep their
    initialisation (the agent has no counterparts of those shapes).

    Beyond the paper, whose reward model starts untrained; tried because in a CPU's few hundred
    reward-model steps an untrained one barely separates demonstrations from a BC policy's play. Measured
    (docs/experiments/interactive-50min.md): in 50 minutes it separated no sooner. The copy is a start, not a
    share: the two models train apart from there. Every encoder parameter must match by name and shape, or
    a ValueError names those that do not (the discriminator's MMT sizes, e.g. `mmt_mlp`, must be the
    agent's)."""
    path = Path(directory) / WEIGHTS
    if not path.is_file():
        raise FileNotFoundError(f"reward_init_from: {path}: missing; need a policy checkpoint directory")
    source = load_file(str(path))
    own = model.state_dict()
    names = [name for name in own if name.startswith(ENCODER_PREFIXES)]
    wrong = [
        f"{name} {tuple(own[name].shape)} vs {tuple(source[name].shape) if name in source else 'absent'}"
        for name in names
        if name not in source or source[name].shape != own[name].shape
    ]
    if wrong:
        raise ValueError(
            f"reward_init_from: {directory}: the policy's encoder differs from the reward model's in "
            f"{len(wrong)} tensors ({'; '.join(wrong[:3])}{'; ...' if len(wrong) > 3 else ''}); give the "
            "discriminator the agent's encoder sizes (discriminator_overrides, e.g. mmt_mlp)"
        )
    with torch.no_grad():
        for name in names:
            own[name].copy_(source[name])
    return names
