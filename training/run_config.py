"""`RunConfig`: the fields a BC run (`training.agent.trainer.TrainConfig`) and an interactive GAIL run
(`training.rl.config.GailTrainConfig`) share: data, run directory, agent, schedule, seed and checkpoints.

Declared and validated once here; each run's config adds its own fields (and `batch_size`, whose default and
meaning differ). No torch here: the `playroom` parser may import the GAIL config.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from training.agent.configuration import AgentConfig, make_config

PRECISIONS = ("auto", "fp32", "bf16")
"""`RunConfig.precision`'s values."""


@dataclass(frozen=True)
class RunConfig:
    """What every training run is configured with."""

    data: tuple[str, ...]
    """Recorded session directories: the demonstrations (in a GAIL run also the reward model's positives and
    setter replay's rooms). A BC run also takes a `playroom generate` output directory for all its
    sessions."""
    out: str
    """Run directory (created; `--resume` continues it)."""
    preset: str = "small"
    """Agent size: a key of `training.agent.configuration.PRESETS`."""
    variant: str = "B.A"
    """Paper agent: a key of `training.agent.configuration.VARIANTS` (B: no auxiliary losses; B.A: the LM and
    OV losses; B-no-vis, B-no-lang)."""
    agent: dict = field(default_factory=dict)
    """AgentConfig field overrides on top of the preset and variant."""
    init_from: str | None = None
    """A checkpoint directory (e.g. training/policies/default, a BC run's step) whose weights start the agent
    instead of a random initialisation (fine-tuning; the paper trains from scratch); its AgentConfig must
    equal this run's. The optimisers (and a GAIL run's reward model) start fresh."""
    steps: int = 1000
    """Optimiser steps in total, a resumed run's too (in a GAIL run the agent learner's; the reward learner
    takes as many)."""
    batch_size: int = 32
    """Unrolls per batch (paper: 192)."""
    unroll: int = 50
    """T, agent steps per unroll (paper: 50)."""
    lr: float = 1e-4
    """The agent's Adam learning rate (paper: 1e-4, BC and RL)."""
    seed: int = 0
    """Seeds everything random in the run: the initial weights and the data order, and the Object-in-View
    pairs (BC) or the rooms, prompts and action sampling (GAIL)."""
    checkpoint_every: int = 100
    """Learner steps between checkpoints (the last step always writes one)."""
    keep_checkpoints: int = 3
    """Newest checkpoints kept (per learner in a GAIL run); older ones are deleted, except a BC run's
    `keep_every` milestones."""
    log_every: int = 10
    """Learner steps between metrics lines."""
    precision: str = "auto"
    """The learners' arithmetic: "fp32"; "bf16" (forward passes and losses under `torch.autocast` to
    bfloat16; weights, gradients and Adam stay float32; a GAIL run's V-trace targets stay float32); or
    "auto": bf16 where the hardware multiplies bfloat16 natively (a CUDA device that supports it, or a CPU
    with AMX tiles), else fp32. Ours, for speed (`playroom bench train` times both); the paper does not say
    what precision it trained in. Runs measured before this field existed trained in fp32 and their configs
    pin it."""
    time_budget_s: float = 0.0
    """Each learner stops after the first step that ends this many seconds of its training (0: run all
    `steps`), with a final checkpoint: runs compared at equal wall-clock (a GAIL run's actor start-up not
    counted). Where it stops depends on the machine's speed. The seconds count across resumes (each
    checkpoint records those trained to it), so a resumed run stops at the same total; `--time-budget`
    raises it to continue a run that spent it."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        object.__setattr__(self, "data", tuple(str(d) for d in self.data))
        if not self.data:
            raise ValueError(f"{name}.data: empty; give at least one recorded session directory")
        for field_name in (
            "steps",
            "batch_size",
            "unroll",
            "checkpoint_every",
            "keep_checkpoints",
            "log_every",
        ):
            value = getattr(self, field_name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}.{field_name}: {value!r}; need a positive integer")
        if self.precision not in PRECISIONS:
            raise ValueError(f"{name}.precision: {self.precision!r}; allowed: {', '.join(PRECISIONS)}")
        if not self.time_budget_s >= 0:
            raise ValueError(f"{name}.time_budget_s: {self.time_budget_s!r}; need seconds >= 0 (0: none)")

    def agent_config(self) -> AgentConfig:
        """Returns the resolved agent config."""
        return make_config(self.preset, self.variant, **self.agent)
