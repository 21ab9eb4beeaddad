"""`AgentConfig`: the sizes of the paper's agent and the weights of its losses; presets are plain instances.

Paper, section "Agent Architecture" and appendices "Agent Architecture" / "Agent Training". `paper` has
every size the appendix gives; where it gives none the value is ours: the Language Matching classifier's
width (`aux_hidden`, the appendix sizes only the Object-in-View MLP), which earlier action components each
head reads (`training.agent.heads`), relative positions on the keys only, clipped at
`max_relative_distance`, and the pre-norm layers (`training.agent.modeling`). The paper gives no parameter
count (`paper` has 35.8M here). `small` trains on two CPU cores; `tiny` is for tests. All three go through
one code path (`training.agent.modeling.Agent`): they differ only in numbers. The YAML files under
`configs/agent/` are these presets written out (`AgentConfig.to_dict`); regenerate them with
`python -m training.agent.configuration configs/agent` (a test checks that they agree).

No torch here: the `playroom` parser may import this module.
"""

from __future__ import annotations

import json
import sys
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

VOCAB_SIZE = 556
"""Ids of `sim.language.VOCAB` (PAD=0, UNK=1, the paper's 551 words, our 3 appended words); a test checks it."""


@dataclass(frozen=True)
class AgentConfig:
    """Sizes of the agent network, its inputs and its loss weights."""

    # ----------------------------------------------------------------------------------------------- inputs
    image_height: int = 72
    """Rows of the RGB observation (paper: 96x72)."""
    image_width: int = 96
    """Columns of the RGB observation."""
    vocab_size: int = VOCAB_SIZE
    """Word ids, PAD (0) and UNK (1) included: `len(sim.language.VOCAB)`."""
    text_tokens: int = 16
    """Ids per text input, prompt and other player's text alike (paper: "a set length of 16")."""
    step_features: int = 3
    """Log-step features given to the no-op policies: log(1 + steps since the last look, key and language
    op). After appendix "Miscellaneous Features", whose counters are steps since the last non-no-op target
    and since the agent last decided to act, the latter as log(steps); one counter per decision and
    log(1 + steps) (defined at 0) are ours."""

    # ----------------------------------------------------------------------------------------------- vision
    stem_stride: int = 1
    """Stride of the first convolution of the first block: 1 in the paper; 2 halves the resolution early
    (the `small` preset's stride-2 stem)."""
    resnet_channels: tuple[int, ...] = (16, 32, 64, 128, 256)
    """Kernels of each residual block (paper: 16, 32, 64, 128, 256)."""
    resnet_pool: tuple[bool, ...] = (False, True, True, True, True)
    """Whether each block max-pools (3x3 window, stride 2) after its first convolution (paper: all but the
    first)."""
    residual_loops: int = 2
    """Residual loops (ReLU, conv, ReLU, conv, + input) per block (paper: two)."""

    # ------------------------------------------------------------------------------------- transformer (MMT)
    d_model: int = 512
    """Width of every token: visual tokens are projected to it, words are embedded in it (paper: 512)."""
    mmt_layers: int = 8
    """Layers of the multi-modal transformer (paper: 8)."""
    mmt_heads: int = 8
    """Attention heads per layer (paper: 8)."""
    mmt_mlp: int = 512
    """Hidden units of each transformer MLP (paper: "size 512 embeddings and MLP layers")."""
    max_relative_distance: int = 64
    """Relative positions (Shaw et al. 2018, which the paper cites) are clipped to +-this; 64 >= 65 tokens - 1
    leaves none clipped (ours: the paper gives no clipping distance)."""
    cls_tokens: int = 2
    """Learned CLS-like output tokens (paper: two)."""

    # ------------------------------------------------------------------------------------------------ memory
    lstm_layers: int = 2
    """LSTM memory layers (paper: two)."""
    lstm_hidden: int = 512
    """Units per LSTM layer (paper: 512); the core output is every layer's output plus the LSTM input."""

    # ------------------------------------------------------------------------------------------------- heads
    head_hidden: int = 512
    """Hidden units of each policy head's MLP (no-ops, move, grab, look, language, value; paper: 512)."""
    look_levels: int = 5
    """Refinements of the hierarchical look (paper: 5; the cell is 2 / 3**5 = 0.0082 wide)."""
    look_lstm: int = 100
    """Units of the look head's LSTM over levels (paper: 100)."""
    aux_hidden: int = 512
    """Hidden units of the Language Matching classifier and of the Object-in-View MLP (paper: 512 for the
    Object-in-View MLP; it gives no size for the agent's LM classifier, so 512 there is ours)."""

    # ------------------------------------------------------------------------------------------------ losses
    language_weight: float = 50.0
    """omega_LANG: weight of the language policy's BC terms, its no-op and its word (paper: 50)."""
    motor_weight: float = 1.0
    """omega_MOVE: weight of the motor BC terms (look, key no-ops, move, grab, look; paper: 1)."""
    lm_weight: float = 1.0
    """omega_LM: weight of the Language Matching loss (paper: 1); 0 switches it off."""
    ov_weight: float = 20.0
    """omega_OV: weight of the Object-in-View loss (paper: 20); 0 switches it off."""
    referent_weight: float = 0.0
    """Weight of the privileged referent-location loss (beyond the paper; `training.agent.referents`): a
    classifier on the core tells which cell of the view holds what the instruction names, or that it is
    not in view. 0 (the paper's agents) builds no referent head."""
    view_map_weight: float = 0.0
    """Weight of the Object-in-View map loss (beyond the paper; `training.agent.losses.view_map`): the
    step's Object-in-View pair asked of each visual token, whether it is seen in that token's cell, from
    the simulator's positions. 0 (the paper's agents) builds no map head."""
    bearing_weight: float = 0.0
    """Weight of the privileged referent-bearing loss (beyond the paper; `training.agent.losses.
    referent_bearing`): a regression head on the core says in which direction from the view axis the
    instruction's referent lies, in view or not (`training.agent.referents.referent_bearings`). 0 (the
    paper's agents) builds no bearing head."""

    # --------------------------------------------------------------------------------------------- ablations
    vision_input: bool = True
    """False zeroes the RGB input (the paper's B(no vis.))."""
    language_input: bool = True
    """False zeroes every text input: prompt, other player's text and previous word (B(no lang.))."""

    def __post_init__(self) -> None:
        for name in (
            "image_height",
            "image_width",
            "vocab_size",
            "text_tokens",
            "step_features",
            "stem_stride",
            "residual_loops",
            "d_model",
            "mmt_layers",
            "mmt_heads",
            "mmt_mlp",
            "max_relative_distance",
            "cls_tokens",
            "lstm_layers",
            "lstm_hidden",
            "head_hidden",
            "look_levels",
            "look_lstm",
            "aux_hidden",
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"AgentConfig.{name}: {value!r}; need a positive integer")
        if self.vocab_size < 3:
            raise ValueError(
                f"AgentConfig.vocab_size: {self.vocab_size}; need PAD, UNK and at least one word"
            )
        if self.stem_stride not in (1, 2):
            raise ValueError(f"AgentConfig.stem_stride: {self.stem_stride}; allowed: 1 (paper) or 2")
        channels, pool = tuple(self.resnet_channels), tuple(self.resnet_pool)
        object.__setattr__(self, "resnet_channels", channels)
        object.__setattr__(self, "resnet_pool", pool)
        if not channels or any(isinstance(c, bool) or not isinstance(c, int) or c < 1 for c in channels):
            raise ValueError(f"AgentConfig.resnet_channels: {channels!r}; need one positive int per block")
        if len(pool) != len(channels) or not all(isinstance(p, bool) for p in pool):
            raise ValueError(
                f"AgentConfig.resnet_pool: {pool!r}; need one bool per block ({len(channels)} blocks)"
            )
        if self.d_model % self.mmt_heads:
            raise ValueError(
                f"AgentConfig.d_model: {self.d_model} is not divisible by mmt_heads={self.mmt_heads}; "
                "pick a head count that divides it"
            )
        if self.look_levels > 8:
            raise ValueError(f"AgentConfig.look_levels: {self.look_levels}; allowed 1-8 (5 in the paper)")
        h, w = self.feature_map
        if h < 1 or w < 1:
            raise ValueError(
                f"AgentConfig: the ResNet reduces {self.image_height}x{self.image_width} to nothing; "
                "use fewer pooling blocks or stem_stride=1"
            )
        for name in (
            "language_weight",
            "motor_weight",
            "lm_weight",
            "ov_weight",
            "referent_weight",
            "view_map_weight",
            "bearing_weight",
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not value >= 0:
                raise ValueError(f"AgentConfig.{name}: {value!r}; need a number >= 0 (0 switches it off)")
            object.__setattr__(self, name, float(value))
        for name in ("vision_input", "language_input"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"AgentConfig.{name}: {getattr(self, name)!r}; need true or false")

    # --------------------------------------------------------------------------------------- derived sizes
    @property
    def feature_map(self) -> tuple[int, int]:
        """(height, width) of the ResNet output (paper: 5x6 from 72x96)."""
        h, w = self.image_height, self.image_width
        if self.stem_stride == 2:
            h, w = (h + 1) // 2, (w + 1) // 2  # 3x3 conv, padding 1, stride 2
        for pooled in self.resnet_pool:
            if pooled:
                h, w = (h + 1) // 2, (w + 1) // 2  # 3x3 max-pool, padding 1, stride 2
        return h, w

    @property
    def visual_tokens(self) -> int:
        """Tokens from the ResNet map (paper: 30)."""
        h, w = self.feature_map
        return h * w

    @property
    def tokens(self) -> int:
        """MMT sequence length: visual, prompt, other's text, previous word, CLS (paper: 30+16+16+1+2=65)."""
        return self.visual_tokens + 2 * self.text_tokens + 1 + self.cls_tokens

    @property
    def core_size(self) -> int:
        """Width of the memory output the heads read: every LSTM layer's output plus the LSTM input
        (paper: 1024 + 1536 = 2560)."""
        return self.lstm_layers * self.lstm_hidden + (self.cls_tokens + 1) * self.d_model

    # --------------------------------------------------------------------------------------- serialisation
    def to_dict(self) -> dict:
        """Returns the config as plain JSON/YAML values (tuples become lists)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict) -> AgentConfig:
        """Returns the config of `values`; unknown keys raise ValueError naming the allowed ones."""
        if not isinstance(values, dict):
            raise ValueError(f"AgentConfig: {type(values).__name__}; need a mapping of field names")
        names = {f.name for f in fields(cls)}
        unknown = set(values) - names
        if unknown:
            raise ValueError(f"AgentConfig: unknown fields {sorted(unknown)}; allowed: {sorted(names)}")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})

    def to_json(self) -> str:
        """Returns the config as one JSON object, keys sorted."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_yaml(cls, path: str | Path) -> AgentConfig:
        """Returns the config in a YAML file: either a preset name under `preset:` plus overrides, or fields."""
        import yaml

        values = yaml.safe_load(Path(path).read_text(encoding="utf-8")) or {}
        if not isinstance(values, dict):
            raise ValueError(f"{path}: need a mapping of AgentConfig fields, got {type(values).__name__}")
        preset = values.pop("preset", None)
        variant = values.pop("variant", None)
        base = make_config(preset or "paper", variant or "B.A")
        return cls.from_dict({**base.to_dict(), **values})


PAPER = AgentConfig()
"""The appendix's sizes: ResNet 16-32-64-128-256, 8x8 MMT at 512, 2x512 LSTM, 512-unit heads (the rest ours,
see the module docstring)."""

SMALL = AgentConfig(
    stem_stride=2,
    resnet_channels=(16, 32, 32),
    resnet_pool=(True, True, True),
    d_model=128,
    mmt_layers=2,
    mmt_heads=4,
    mmt_mlp=256,
    lstm_layers=1,
    lstm_hidden=256,
    head_hidden=128,
    look_lstm=64,
    aux_hidden=128,
)
"""Sized to train on two CPU cores: a stride-2 stem, three IMPALA-style blocks (the same 6x5 map), d=128."""

TINY = AgentConfig(
    stem_stride=2,
    resnet_channels=(8, 8, 8),
    resnet_pool=(True, True, True),
    residual_loops=1,
    d_model=32,
    mmt_layers=1,
    mmt_heads=2,
    mmt_mlp=32,
    lstm_layers=2,
    lstm_hidden=32,
    head_hidden=32,
    look_lstm=16,
    aux_hidden=32,
)
"""For tests: every component present (two LSTM layers, both CLS tokens), a few thousand weights each."""

PRESETS: dict[str, AgentConfig] = {"paper": PAPER, "small": SMALL, "tiny": TINY}
"""Named sizes."""

VARIANTS: dict[str, dict] = {
    "B": {"lm_weight": 0.0, "ov_weight": 0.0},
    "B.A": {"lm_weight": 1.0, "ov_weight": 20.0},
    "B-no-vis": {"lm_weight": 0.0, "ov_weight": 0.0, "vision_input": False},
    "B-no-lang": {"lm_weight": 0.0, "ov_weight": 0.0, "language_input": False},
}
"""The paper's BC agents as overrides: B (behavioural cloning alone), B·A (with the auxiliary losses LM and
OV), B(no vis.) (vision zeroed) and B(no lang.) (language inputs zeroed). The ablations are of B."""


def make_config(preset: str = "paper", variant: str = "B.A", **overrides) -> AgentConfig:
    """Returns a preset's config with a paper variant's switches and any field overrides applied."""
    if preset not in PRESETS:
        raise ValueError(f"preset: {preset!r}; allowed: {sorted(PRESETS)}")
    if variant not in VARIANTS:
        raise ValueError(f"variant: {variant!r}; allowed: {sorted(VARIANTS)}")
    return replace(PRESETS[preset], **VARIANTS[variant], **overrides)


def write_presets(directory: str | Path) -> list[Path]:
    """Writes each preset as `<name>.yaml` (every field, the B·A variant) and returns the paths."""
    import yaml

    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, config in PRESETS.items():
        path = out / f"{name}.yaml"
        header = f"# AgentConfig preset {name!r}; regenerate: python -m training.agent.configuration {out}\n"
        path.write_text(header + yaml.safe_dump(config.to_dict(), sort_keys=False), encoding="utf-8")
        paths.append(path)
    return paths


if __name__ == "__main__":
    for written in write_presets(sys.argv[1] if len(sys.argv) > 1 else "configs/agent"):
        print(written)
