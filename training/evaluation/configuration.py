"""`EvalModelConfig`: the evaluation model's sizes and losses, with the `paper`, `small` and `tiny` presets.

The `paper` preset is the transformer model of appendix "Evaluation models" (RC·S·Tr): a ResNet-50 whose
output is replaced by a 512-d vector, 512-d token, segment (4) and position (60) embeddings, 16 blocks of
16-head standard (unmasked) attention without dropout, the mean of the non-dummy outputs concatenated with
the two dummy outputs, and an MLP of two 512-unit hidden layers; batch 32. `small` is the CPU deviation
(16 of the 32 frames, a 3-stage residual CNN on frames pooled to 36x48, d=128, 2 blocks of 4 heads): a
2-core machine trains it in minutes (about 0.7 s per batch of 32), where the paper preset would take hours. `tiny` is for tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

VOCAB_SIZE = 556
"""Ids of `sim.language` (pad, unk, the paper's vocabulary, appended words): checked at build time."""


@dataclass(frozen=True)
class EvalModelConfig:
    """Sizes, inputs and loss weights of the evaluation model."""

    num_frames: int = 32
    """Frames per episode (appendix: "x frames ... default x = 32")."""
    instruction_tokens: int = 16
    """Setter instruction ids (appendix: 16)."""
    answer_tokens: int = 10
    """Solver emission ids (appendix: 10)."""
    frame_pool: int = 1
    """Average-pool each 72x96 frame by this factor before the vision network (1 = full resolution)."""
    vision: str = "resnet50"
    """"resnet50" (bottleneck blocks 3-4-6-3, the paper's), "cnn" (basic residual stages below) or "agent"
    (a trained agent's ResNet, frozen: see `agent_vision`)."""
    agent_vision: dict | None = field(default=None, hash=False)
    """For vision "agent": the `AgentConfig` dict of the agent whose ResNet encodes the frames. Its weights
    are copied in when training starts (`TrainEvalModelConfig.agent_vision_from`) and saved with the model,
    so a model directory stays self-contained; the encoder stays frozen and its visual tokens (all of them,
    in raster order) are projected to one `d_model` vector per frame."""
    cnn_channels: tuple[int, ...] = (16, 32, 64)
    """Channels of the "cnn" stages (each halves the resolution)."""
    spatial_grid: tuple[int, int] = (1, 1)
    """Rows and columns the vision network's last feature map is average-pooled to before its projection:
    (1, 1) is a global average; a grid keeps where in view things are (centred and near, or at the edge)."""
    instruction_attention: bool = False
    """Vision "agent" only: each frame's token also gets an attention read-out of its visual tokens (each
    projected, with a learned position per token) queried by the instruction, so the model can look up the
    named object in every frame (a multiplicative instruction-vision match a single linear projection of
    the whole view cannot express). A deviation beyond the appendix, which feeds one vector per frame."""
    temporal_shift: bool = False
    """Temporal shift modules in the "cnn" blocks (the paper's TSM variants, e.g. RCT·S·SF)."""
    d_model: int = 512
    """Width of the embeddings and the transformer (appendix: 512)."""
    heads: int = 16
    """Self-attention heads (appendix: 16)."""
    layers: int = 16
    """Transformer blocks (appendix: 16)."""
    mlp_hidden: tuple[int, ...] = (512, 512)
    """Hidden layers of the output MLP (appendix: two of 512)."""
    vocab_size: int = VOCAB_SIZE
    """Token ids (the agent's vocabulary)."""
    success_frame_head: bool = False
    """Add the success-frame head: logits over `num_frames + 1` positions (the last = no success)."""
    elm_weight: float = 0.5
    """Weight w of the convex combination (1 - w) L_EV + w L_ELM (appendix grid: 0, 0.5, 1)."""
    success_frame_weight: float = 1.0
    """Weight of the success-frame cross entropy (when the head is on)."""
    elm_shared_head: bool = False
    """Score ELM pairs with the success head itself (the paper's Eq. ELM uses r) instead of a separate head."""
    dummy_tokens: int = 2
    """CLS-like dummy inputs (appendix: 2)."""
    extra: dict = field(default_factory=dict, compare=False)
    """Free-form notes carried into checkpoints (not used by the model)."""

    def __post_init__(self) -> None:
        if self.vision not in ("resnet50", "cnn", "agent"):
            raise ValueError(f"EvalModelConfig.vision: {self.vision!r}; allowed: 'resnet50', 'cnn', 'agent'")
        if (self.vision == "agent") != (self.agent_vision is not None):
            raise ValueError(
                "EvalModelConfig.agent_vision: set it (an AgentConfig dict) exactly when vision is 'agent'"
            )
        if self.instruction_attention and self.vision != "agent":
            raise ValueError(
                f"EvalModelConfig.instruction_attention: needs vision 'agent' (its visual tokens); got {self.vision!r}"
            )
        if self.vision == "agent" and self.frame_pool != 1:
            raise ValueError(
                f"EvalModelConfig.frame_pool: {self.frame_pool}; vision 'agent' needs 1 (the agent's 72x96 view)"
            )
        if self.d_model % self.heads:
            raise ValueError(
                f"EvalModelConfig.d_model {self.d_model} is not divisible by heads {self.heads}; "
                "pick heads that divide d_model"
            )
        if self.frame_pool < 1 or 72 % self.frame_pool or 96 % self.frame_pool:
            raise ValueError(f"EvalModelConfig.frame_pool: {self.frame_pool}; need a divisor of 72 and 96")
        if not 0.0 <= self.elm_weight <= 1.0:
            raise ValueError(f"EvalModelConfig.elm_weight: {self.elm_weight}; need a value in [0, 1]")
        if len(self.spatial_grid) != 2 or min(self.spatial_grid) < 1:
            raise ValueError(f"EvalModelConfig.spatial_grid: {self.spatial_grid}; need (rows, columns) >= 1")
        for name in ("num_frames", "instruction_tokens", "answer_tokens", "layers", "dummy_tokens"):
            if getattr(self, name) < 1:
                raise ValueError(f"EvalModelConfig.{name}: {getattr(self, name)}; need at least 1")

    @property
    def sequence_length(self) -> int:
        """Inputs to the transformer (appendix: 2 + 32 + 16 + 10 = 60 position embeddings)."""
        return self.dummy_tokens + self.num_frames + self.instruction_tokens + self.answer_tokens

    def to_dict(self) -> dict:
        """Returns the config as JSON-ready values."""
        return {
            f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v) for f in fields(self)
        }

    @classmethod
    def from_dict(cls, values: dict) -> EvalModelConfig:
        """Returns the config of `to_dict` output; raises ValueError naming an unknown key."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ValueError(f"EvalModelConfig: unknown keys {unknown}; allowed: {sorted(names)}")
        tuples = {"cnn_channels", "mlp_hidden", "spatial_grid"}
        return cls(**{k: tuple(v) if k in tuples else v for k, v in values.items()})


PRESETS: dict[str, EvalModelConfig] = {
    "paper": EvalModelConfig(),
    "small": EvalModelConfig(
        num_frames=16, frame_pool=2, vision="cnn", cnn_channels=(16, 32, 32), d_model=128, heads=4,
        layers=2, mlp_hidden=(128, 128),
    ),
    "tiny": EvalModelConfig(
        num_frames=4, frame_pool=4, vision="cnn", cnn_channels=(8, 8), d_model=32, heads=2, layers=1,
        mlp_hidden=(32,),
    ),
}  # fmt: skip
"""Named presets (data, not code paths)."""


def preset(name: str, **overrides) -> EvalModelConfig:
    """Returns a preset with fields overridden; raises ValueError naming an unknown preset."""
    if name not in PRESETS:
        raise ValueError(f"eval model preset {name!r}; allowed: {sorted(PRESETS)}")
    return replace(PRESETS[name], **overrides)
