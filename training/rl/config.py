"""`GailTrainConfig`: one interactive GAIL run (agent, reward model, actors, learners), from YAML.

A `playroom train CONFIG.yaml` whose YAML says `kind: gail` is one of these (without `kind`, or
`kind: bc`, it is the BC trainer's `TrainConfig`). The paper's agents are flags of it (table "Agent
Nomenclature"): BG (BC + GAIL, no auxiliary losses anywhere), BG·A (with LM and OV on the agent, LM and
RandAugment on the discriminator), BGR·A (and setter replay in half the online episodes), G·A (GAIL alone,
the discriminator regularised); `dagger` adds scripted-expert labels on the agent's own states.

By default a run is the paper's in four settings that are easy to get wrong (issue 29): V-trace ratios per
policy head (`vtrace_ratios`), the discriminator's buffer e_{t-16} ... e_t carried across unroll starts
(`training.rl.discriminator_config.DiscriminatorConfig.history`, `carry_history`), demonstrations strided by
skipping (`stride_mode`) and a 15 Hz agent (`action_repeat`). Each has a named alternative.

No torch here: the `playroom` parser may import this module.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from training.config_overlay import resolve_config
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS, DiscriminatorConfig
from training.run_config import RunConfig

KIND = "gail"
"""The `kind:` of a GAIL config YAML."""
STRIDE_MODES = ("skip", "merge")
"""`stride_mode` values, the paper's first: `recordings.unroll.STRIDE_MODES`, repeated so that this module
imports nothing of the data pipeline (a test keeps the two equal)."""
ANSWER_FORMS = ("phrase", "word")
"""`dagger_answers` values: `sim.scripted.config.ANSWER_FORMS`, repeated so that the parser does not import the
simulator (a test keeps the two equal)."""
FETCH_STYLES = ("walk-then-aim", "watch")
"""`dagger_fetch` values: `sim.scripted.config.FETCH_STYLES`, repeated as `ANSWER_FORMS` is."""
VTRACE_RATIOS = ("per_head", "joint")
"""`vtrace_ratios` values (`training.rl.interactive.LearnerConfig`): a ratio per policy head (the paper's),
or one for the whole action."""


@dataclass(frozen=True)
class GailTrainConfig(RunConfig):
    """One interactive training run; the fields it shares with a BC run are `training.run_config.RunConfig`'s
    (`batch_size` is its own: its default and meaning differ)."""

    value_at_chance: bool = False
    """Start the agent's value head at the discounted return of a reward model at chance, ln 2 / (1 - gamma)
    (`training.rl.interactive.start_value_at_chance`), instead of the 0 a BC policy's untrained value head
    gives, which makes every early advantage large and positive. Beyond the paper (it trains from scratch);
    a resumed run keeps its checkpoint's value head."""
    discriminator: str = "small"
    """Reward-model size: a key of `training.rl.discriminator_config.DISCRIMINATOR_PRESETS`."""
    discriminator_overrides: dict = field(default_factory=dict)
    """DiscriminatorConfig field overrides (e.g. lm_weight: 0, augment: false for BG)."""
    reward_init_from: str | None = None
    """A policy checkpoint directory whose ResNet, word embedding and MMT start the reward model's encoder
    (`training.rl.discriminator.init_from_policy`; its sizes must match, e.g. `mmt_mlp` through
    discriminator_overrides). Beyond the paper (its reward model starts untrained); a resumed run keeps its
    checkpoint's reward model."""
    bc: bool = True
    """Train on the BC batch (False: G·A)."""
    setter_replay: float = 0.0
    """Fraction of online actors that replay a demonstration's room and setter (paper's BGR·A: half)."""
    rl: bool = True
    """Train on the RL batch by V-trace with the reward model's reward (False with `dagger`: B·A + DAgger)."""
    dagger: bool = False
    """Online solvers' states get scripted-expert BC labels (DAgger; beyond the paper). The expert must
    understand the instruction, so pair it with setter replay."""
    dagger_answers: str = "word"
    """How the DAgger expert words its answers (`sim.scripted.SolverConfig.answer_form`): "word", the answer
    alone, as `playroom generate` says them by default; "phrase" ("it is red"), as the demonstrations before
    `--answers word` did (an agent cloned from phrases answered with a phrase's lead word,
    docs/experiments/solver-competence.md, "Answer words")."""
    dagger_answer_until_said: bool = False
    """The DAgger expert labels its answer on every step from when its plan answers until the agent has
    said it (True), or once, as its plan says it (False, as before). Ours: an agent that missed the moment
    to answer otherwise gets no answer label for the rest of the episode
    (docs/experiments/solver-competence.md, "What the expert labels"). Unmeasured."""
    dagger_fetch: str = "walk-then-aim"
    """How the DAgger expert gets an object it is to pick up (`sim.scripted.SolverConfig.fetch`):
    "walk-then-aim", as every demonstration set before `playroom generate --fetch` (to about 0.8 m looking
    ahead, the last metre blind, then aim); "watch" (ours), the object kept in view on the way and grabbed
    as soon as it is the agent's grasp target. Pair it with demonstrations of the same style."""
    replay_ends_with_recording: bool = True
    """A setter-replay episode ends where its demonstration ended (True, as setter replay here always did),
    or runs on to `episode_steps` with the replayed setter silent (False; ours, for DAgger: an agent slower
    than its demonstrator is otherwise cut off before the expert labels its grab or its answer,
    docs/experiments/solver-competence.md, "DAgger against BC at equal CPU time"). Unmeasured."""
    online_condense_noops: int | None = None
    """Idle steps in a row an online solver's memory takes in (`ActorConfig.condense_noops`): None, every
    step (as RL needs: V-trace and the reward model see every step); 2, as the agent plays live and in the
    probes (`training.agent.policy.Policy`), the steps condensed away left out of the online unrolls as BC's
    preprocessing leaves them out of demonstrations. Ours, for DAgger (`rl: false` only): an agent stepped
    every step idles far outside its training data, and the expert labels states the probes never reach
    (docs/experiments/solver-competence.md, "What the expert labels")."""
    batch_size: int = 8
    """B: unrolls per BC batch and per RL batch, 2 x B in all (paper: 192)."""
    betas: tuple[float, float] = (0.0, 0.999)
    """Agent Adam betas (paper: 0, 0.999)."""
    reward_lr: float = 1e-4
    """Discriminator Adam learning rate (paper: 1e-4)."""
    reward_betas: tuple[float, float] = (0.9, 0.999)
    """Discriminator Adam betas (paper: 0.9, 0.999)."""
    gamma: float = 0.9
    """Discount (paper: 0.9)."""
    entropy_cost: float = 1e-5
    """Entropy scale (paper: 1e-5)."""
    episode_steps: int = 900
    """Observation steps per interactive episode (30 s at 30 Hz, whatever `action_repeat`; the paper's 120 s
    is too long for a CPU actor)."""
    action_repeat: int = 2
    """Observation steps each agent action is held for: 2 is the paper's 15 Hz GAIL agent (appendix "GAIL
    Data Processing": "the actions were sampled by the agent at 15 frames per second, with each action
    repeated for two time steps in a row"), 1 acts every step (30 Hz, ours before issue 29). The
    demonstrations (BC batch and the reward model's positives) are strided to match (`stride_mode`), and
    the agent's checkpoints record it (`training.rl.action_repeat`) so probes play it at its rate."""
    stride_mode: str = "skip"
    """How demonstrations are strided by `action_repeat` (`recordings.unroll.apply_stride`): "skip" keeps
    every n-th observation and its own action (paper, same appendix: "we strided the data and used every
    other observation and original action"); "merge" merges each pair (any move, mean look, any grab), ours,
    unmeasured, for action_repeat 2 only. Either keeps the dropped steps' words and heard text."""
    vtrace_ratios: str = "per_head"
    """V-trace importance ratios: "per_head", one for the movement policy and one for the language policy
    (`training.rl.interactive.POLICY_HEADS`), each head's returns and advantages from its own (paper,
    appendix "Reinforcement Learning": "The returns R_t for each policy head were computed independently
    using the respective off-policy corrections"); "joint", one ratio for the whole action (ours before
    issue 29: the product of every component's ratio, clipped far more often than either head's)."""
    online_actors: int = 2
    """Interactive plus setter-replay actors."""
    actor_envs: int = 1
    """Rooms each online actor plays side by side, its agent steps batched (`ActorConfig.envs`; the paper's
    online actors play 4 each, appendix "Actors")."""
    dataset_actors: int = 1
    """Actors that cut demonstration unrolls into BC and reward-model batches."""
    probe_every: int = 0
    """Agent-learner steps between probe evaluations by the probe actor (0: no probe actor)."""
    probe_episodes: int = 2
    """Episodes per probe task per evaluation."""
    stall_timeout_s: float = 1800.0
    """The run fails when neither learner takes a step for this long (0: wait for ever): a blocked actor or
    queue becomes an error naming each learner's step and queue's fill, not a hang."""
    queue_size: int = 4
    """Capacity of each queue (batches or unrolls): actors wait when a learner falls behind."""
    actor_cpus: float = 0.25
    """CPUs Ray reserves per actor (fractions let a 2-core machine host every actor: all of them together
    must fit the CPUs Ray has, or the run stops at once with an error naming this field)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "betas", tuple(float(b) for b in self.betas))
        object.__setattr__(self, "reward_betas", tuple(float(b) for b in self.reward_betas))
        for name in (
            "episode_steps",
            "online_actors",
            "actor_envs",
            "dataset_actors",
            "probe_episodes",
            "queue_size",
            "action_repeat",
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"GailTrainConfig.{name}: {value!r}; need a positive integer")
        if self.stride_mode not in STRIDE_MODES:
            raise ValueError(f"GailTrainConfig.stride_mode: {self.stride_mode!r}; allowed: {STRIDE_MODES}")
        if self.stride_mode == "merge" and self.action_repeat > 2:
            raise ValueError(
                f"GailTrainConfig.stride_mode: 'merge' merges step pairs, but action_repeat is "
                f"{self.action_repeat}; use action_repeat 1 or 2, or stride_mode 'skip'"
            )
        if self.dagger_fetch not in FETCH_STYLES:
            raise ValueError(
                f"GailTrainConfig.dagger_fetch: {self.dagger_fetch!r}; allowed: {', '.join(FETCH_STYLES)}"
            )
        if self.dagger_answers not in ANSWER_FORMS:
            raise ValueError(
                f"GailTrainConfig.dagger_answers: {self.dagger_answers!r}; allowed: {', '.join(ANSWER_FORMS)}"
            )
        if self.vtrace_ratios not in VTRACE_RATIOS:
            raise ValueError(
                f"GailTrainConfig.vtrace_ratios: {self.vtrace_ratios!r}; allowed: {VTRACE_RATIOS}"
            )
        if not 0.0 <= self.setter_replay <= 1.0:
            raise ValueError(
                f"GailTrainConfig.setter_replay: {self.setter_replay!r}; need a fraction in [0, 1]"
            )
        if self.probe_every < 0:
            raise ValueError(
                f"GailTrainConfig.probe_every: {self.probe_every}; need >= 0 (0 switches it off)"
            )
        if not (self.lr > 0 and self.reward_lr > 0 and 0 < self.gamma <= 1 and self.entropy_cost >= 0):
            raise ValueError("GailTrainConfig: need lr, reward_lr > 0, gamma in (0, 1], entropy_cost >= 0")
        if self.value_at_chance and not (self.rl and self.gamma < 1):
            raise ValueError(
                "GailTrainConfig.value_at_chance: needs rl: true and gamma < 1 (the return at chance is "
                f"ln 2 / (1 - gamma)); got rl={self.rl}, gamma={self.gamma}"
            )
        if not (self.bc or self.rl or self.dagger):
            raise ValueError(
                "GailTrainConfig: bc, rl and dagger are all false; nothing would train the agent"
            )
        if self.online_condense_noops is not None:
            n = self.online_condense_noops
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise ValueError(
                    f"GailTrainConfig.online_condense_noops: {n!r}; need None or a positive integer"
                )
            if self.rl:
                raise ValueError(
                    "GailTrainConfig.online_condense_noops: needs rl: false (V-trace and the reward model "
                    "see every online step); set it to null or rl to false"
                )
        if not self.stall_timeout_s >= 0:
            raise ValueError(
                f"GailTrainConfig.stall_timeout_s: {self.stall_timeout_s!r}; need seconds >= 0 (0: no limit)"
            )
        if not self.actor_cpus >= 0:
            raise ValueError(f"GailTrainConfig.actor_cpus: {self.actor_cpus!r}; need >= 0")
        self.agent_config()  # validates preset, variant and overrides
        self.discriminator_config()

    @property
    def replay_actors(self) -> int:
        """Online actors that run setter replay."""
        return round(self.online_actors * self.setter_replay)

    def discriminator_config(self) -> DiscriminatorConfig:
        """Returns the resolved `DiscriminatorConfig`."""
        if self.discriminator not in DISCRIMINATOR_PRESETS:
            raise ValueError(
                f"GailTrainConfig.discriminator: {self.discriminator!r}; allowed: {sorted(DISCRIMINATOR_PRESETS)}"
            )
        base = DISCRIMINATOR_PRESETS[self.discriminator].to_dict()
        return DiscriminatorConfig.from_dict({**base, **self.discriminator_overrides})

    def to_dict(self) -> dict:
        """Returns the config as plain JSON values, `kind` included."""
        values = asdict(self)
        return {"kind": KIND, **{k: list(v) if isinstance(v, tuple) else v for k, v in values.items()}}

    @classmethod
    def from_dict(cls, values: dict, source: str = "GailTrainConfig") -> GailTrainConfig:
        """Returns the config of `values` (a `kind: gail` mapping); unknown keys name the allowed ones."""
        values = dict(values)
        kind = values.pop("kind", KIND)
        if kind != KIND:
            raise ValueError(f"{source}: kind {kind!r}; this config is kind: {KIND}")
        names = set(cls.__dataclass_fields__)
        unknown = set(values) - names
        if unknown:
            raise ValueError(f"{source}: unknown fields {sorted(unknown)}; allowed: {sorted(names)}")
        return cls(**values)

    @classmethod
    def from_yaml(cls, path: str | Path) -> GailTrainConfig:
        """Returns the config of a YAML file, or of an overlay on one.

        An overlay names its base file (`base: ../train/bgra_small.yaml`, relative to the overlay) and
        states only the keys that differ; a mapping such as `agent:` or `discriminator_overrides:` merges
        key by key into the base's (`training.config_overlay.resolve_config`). A key that is not a
        GailTrainConfig field, in the file or any of its bases, is an error naming it; so are a missing
        base and a cycle of bases.
        """
        values = resolve_config(path, fields={*cls.__dataclass_fields__, "kind"}, owner=cls.__name__)
        return cls.from_dict(values, source=str(path))


def config_kind(path: str | Path) -> str:
    """Returns the `kind:` of a training YAML or of its bases ("bc" when absent), for `playroom train`."""
    kind = resolve_config(path).get("kind", "bc")
    if kind not in ("bc", KIND):
        raise ValueError(
            f"{path}: kind {kind!r}; allowed: bc (behavioural cloning), {KIND} (interactive GAIL)"
        )
    return kind
