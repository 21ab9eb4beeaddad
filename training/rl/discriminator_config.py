"""`DiscriminatorConfig`: the GAIL discriminator's sizes and loss weights, and its named presets.

The network they size is `training.rl.discriminator` (paper, appendix "GAIL Discriminator Architecture").
No torch here: `training.rl.config` (which the `playroom` parser may import) resolves a run's reward model
from these.

Ours where the appendix gives no number: the MMT's depth, heads and MLP width (taken from the agent's MMT,
which the appendix points to), the temporal transformer's MLP width (its embedding width, 256), the
linear map of e_t to 256, and the agent's layers (`training.agent.modeling.TransformerLayer`: pre-norm,
relative positions as key embeddings only).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

from training.agent.configuration import PAPER, VOCAB_SIZE, AgentConfig

GAIL_WEIGHT = 0.01
"""alpha: L_LM + alpha L_GAIL (appendix "Language Matching (LM)" of the discriminator; table: 1e-2)."""


@dataclass(frozen=True)
class DiscriminatorConfig:
    """Sizes of the discriminator and the weights of its losses; `DISCRIMINATOR_PRESETS` names them."""

    image_height: int = 72
    """Rows of the RGB observation (paper: 96x72)."""
    image_width: int = 96
    """Columns of the RGB observation."""
    vocab_size: int = VOCAB_SIZE
    """Word ids, as the agent's."""
    text_tokens: int = 16
    """Ids of the other player's text buffer (paper: 16)."""
    stem_stride: int = 1
    """Stride of the first convolution (1 in the paper; 2 for the CPU presets)."""
    resnet_channels: tuple[int, ...] = (16, 32, 64, 128, 256)
    """Kernels per residual block ("the same ResNet architecture as the agent": 16, 32, 64, 128, 256)."""
    resnet_pool: tuple[bool, ...] = (False, True, True, True, True)
    """Whether each block max-pools, as the agent's."""
    residual_loops: int = 2
    """Residual loops per block, as the agent's."""
    d_model: int = 256
    """MMT width: e_t = [CLS1, CLS2, mean] is 3 x d_model (paper: a 768-d vector, so 256)."""
    mmt_layers: int = 8
    """MMT layers (the paper points at the agent's MMT: 8)."""
    mmt_heads: int = 8
    """MMT heads (as the agent's: 8)."""
    mmt_mlp: int = 256
    """MMT MLP width (the agent's MMT has MLPs of its width, so 256 here)."""
    lm_hidden: int = 256
    """Hidden units of the two-layer Language Matching MLP (paper: 256)."""
    history: int = 9
    """Slots of the temporal buffer, e_t included: the paper's "8 previous MMT outputs strided by 2 steps:
    e_{t-16}, e_{t-14}, ..., e_{t-2}, e_t" (appendix "Buffered Memory") are 9 with e_t, spanning 16 agent
    steps, its "32 real time frames" at 2 frames a step. (Before issue 29 this was 8 with e_t, 14 steps.)"""
    history_stride: int = 2
    """Agent steps between buffered outputs (paper: strided by 2)."""
    carry_history: bool = True
    """Whether an unroll's first steps buffer the e's of the steps before it in the same episode (the paper's
    reward-model state, kept between steps and reset at each episode's start, appendix "Actors"): unrolls
    then carry a `DiscContext` of `window - 1` steps. False cuts the buffer at every unroll start, so the
    first `window - 1` steps of each unroll see a shorter history (ours before issue 29)."""
    temporal_d: int = 256
    """Width of the temporal transformer (paper: 256)."""
    temporal_layers: int = 2
    """Layers of the temporal transformer (paper: 2)."""
    temporal_heads: int = 4
    """Heads of the temporal transformer (paper: 4)."""
    head_hidden: int = 256
    """Hidden units of the final MLP to D_t (paper: 256)."""
    gail_weight: float = GAIL_WEIGHT
    """alpha of L_LM + alpha L_GAIL (paper: 0.01)."""
    lm_weight: float = 1.0
    """Weight of L_LM (1 in the paper; 0 switches Language Matching off: the BG ablation)."""
    augment: bool = True
    """RandAugment on the training images (the paper's "A" of the discriminator; False for BG)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "resnet_channels", tuple(self.resnet_channels))
        object.__setattr__(self, "resnet_pool", tuple(self.resnet_pool))
        for name in ("history", "history_stride", "temporal_d", "temporal_layers", "temporal_heads"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"DiscriminatorConfig.{name}: {value!r}; need a positive integer")
        if self.temporal_d % self.temporal_heads:
            raise ValueError(
                f"DiscriminatorConfig.temporal_d: {self.temporal_d} is not divisible by temporal_heads="
                f"{self.temporal_heads}"
            )
        for name in ("carry_history", "augment"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"DiscriminatorConfig.{name}: {getattr(self, name)!r}; need true or false")
        for name in ("gail_weight", "lm_weight"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"DiscriminatorConfig.{name}: {getattr(self, name)!r}; need a number >= 0")
        self.encoder_config()  # validates the encoder sizes with the agent's rules

    @property
    def window(self) -> int:
        """Agent steps the buffer spans, e_t's included: (history - 1) * stride + 1 (17 in the paper: t-16..t)."""
        return (self.history - 1) * self.history_stride + 1

    def encoder_config(self) -> AgentConfig:
        """Returns the encoder's sizes as an `AgentConfig` (to build the same ResNet and MMT layers)."""
        return replace(
            PAPER,
            image_height=self.image_height,
            image_width=self.image_width,
            vocab_size=self.vocab_size,
            text_tokens=self.text_tokens,
            stem_stride=self.stem_stride,
            resnet_channels=self.resnet_channels,
            resnet_pool=self.resnet_pool,
            residual_loops=self.residual_loops,
            d_model=self.d_model,
            mmt_layers=self.mmt_layers,
            mmt_heads=self.mmt_heads,
            mmt_mlp=self.mmt_mlp,
        )

    def temporal_config(self) -> AgentConfig:
        """Returns the temporal transformer's layer sizes as an `AgentConfig`."""
        return replace(
            PAPER,
            d_model=self.temporal_d,
            mmt_heads=self.temporal_heads,
            mmt_mlp=self.temporal_d,
            max_relative_distance=self.history,
        )

    @property
    def context_steps(self) -> int:
        """Steps before an unroll that its buffers reach back to: `window - 1`, or 0 without `carry_history`."""
        return self.window - 1 if self.carry_history else 0

    def to_dict(self) -> dict:
        """Returns the config as plain JSON values."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict) -> DiscriminatorConfig:
        """Returns the config of `values`; unknown keys raise ValueError naming the allowed ones."""
        names = {f.name for f in fields(cls)}
        unknown = set(values) - names
        if unknown:
            raise ValueError(
                f"DiscriminatorConfig: unknown fields {sorted(unknown)}; allowed: {sorted(names)}"
            )
        return cls(**values)


DISCRIMINATOR_PRESETS: dict[str, DiscriminatorConfig] = {
    "paper": DiscriminatorConfig(),
    "small": DiscriminatorConfig(
        stem_stride=2,
        resnet_channels=(16, 32, 32),
        resnet_pool=(True, True, True),
        d_model=128,
        mmt_layers=2,
        mmt_heads=4,
        mmt_mlp=128,
        lm_hidden=128,
        temporal_d=128,
        head_hidden=128,
    ),
    "tiny": DiscriminatorConfig(
        stem_stride=2,
        resnet_channels=(8, 8, 8),
        resnet_pool=(True, True, True),
        residual_loops=1,
        d_model=32,
        mmt_layers=1,
        mmt_heads=2,
        mmt_mlp=32,
        lm_hidden=32,
        temporal_d=32,
        temporal_heads=4,
        head_hidden=32,
    ),
}
"""`paper` has every size the appendix gives, and ours where it gives none (this module's docstring); `small`
matches the agent's `small` encoder sizes for 2 CPU cores (e_t is 384-d, not 768); `tiny` is for tests."""
