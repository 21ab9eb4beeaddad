"""Interactive training: the agent as setter and solver in one room, setter replay, and the two learner steps.

Paper, section "Interactive Training" and appendices "GAIL and Interactive Training" / "Distributed Training
Infrastructure". One model is instantiated twice in a room: as the setter (with a prompt drawn with the
paper's weights) and as the solver. With setter replay the room and the setter's actions come step by step
from a recorded demonstration instead. Only the solver's trajectory is kept: the reward model scores it
(reward r_t = -ln(1 - D_t) of observation t) and the agent learns from it by V-trace.

`OnlineActor.unroll()` returns T + 1 solver steps as numpy arrays (`UNROLL_KEYS`): IMPALA's layout, where the
last step is the bootstrap observation and also the first step of the next unroll; the LSTM state before
the first step is stored with it, so the learner re-runs the agent from where the actor was. Inputs are
recorded as the acting `Policy` built them (`step_batch` returns each step's network inputs and heads), so
acting and learning read the same rules. An actor may play several rooms side by side (`ActorConfig.envs`),
all their agent steps in one batched forward. With `dagger`, a scripted expert solver (`sim.scripted`, noise off) watches
the agent's own states and its actions become BC labels there (DAgger; impossible with human data).

`agent_learner_step` takes a BC batch of demonstration unrolls and an RL batch of online unrolls (2 x B);
`reward_learner_step` takes a demonstration batch and an agent batch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import torch

from recordings.reader import EpisodeReader
from sim import language
from sim.actions import AvatarAction
from sim.room_spec import RoomSpec
from training.agent.heads import action_entropy, action_log_prob
from training.agent.inputs import PAD_ID, AgentActions, AgentInputs, actions_from_arrays
from training.agent.losses import LANGUAGE_TERMS, MOTOR_TERMS, Batch, behavioural_cloning, compute_losses
from training.agent.modeling import Agent, AgentState
from training.agent.policy import Policy, step_batch
from training.rl.discriminator import DiscInputs, Discriminator, RewardModel, discriminator_losses
from training.rl.vtrace import ENTROPY_COST, GAMMA, actor_critic_losses, discounts_from_first

INPUT_KEYS = ("rgb", "prompt", "other", "prev_word", "step_features", "spoke", "first")
ACTION_KEYS = ("look_op", "look", "key_op", "move", "grab", "lang_op", "word")
UNROLL_KEYS = (*INPUT_KEYS, *ACTION_KEYS, "behaviour_log_prob", "reward", "h", "c")
"""An online unroll: inputs (T + 1, ...), actions, behaviour log-prob and reward (T, ...), state (layers, H);
with DAgger also `expert_move`, `expert_look`, `expert_grab`, `expert_word` (T, ...)."""


@dataclass(frozen=True)
class ActorConfig:
    """What an online actor plays."""

    unroll: int = 50
    """Steps per unroll T (paper: 50)."""
    episode_steps: int = 900
    """Observation steps before an interactive episode ends (30 s; the paper's limit is 120 s, shortened so a
    CPU actor finishes episodes); a replayed episode also ends with its recording."""
    setter_replay: bool = False
    """Replay a demonstration's room and setter actions instead of running the agent as setter."""
    dagger: bool = False
    """Label the agent's own solver states with a scripted expert's actions."""
    seed: int = 0
    """Seeds rooms, prompts, demonstration choice and the agent's sampling."""
    envs: int = 1
    """Rooms the actor plays side by side: every agent step of all of them (solvers and agent setters) is
    one batched forward (`training.agent.policy.step_batch`), and each T steps give `envs` unrolls.
    Batch-1 inference is most of an actor's step on a CPU; one room is the paper's actor."""

    def __post_init__(self) -> None:
        for name in ("unroll", "episode_steps", "envs"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"ActorConfig.{name}: {value!r}; need a positive integer")


class SetterReplay:
    """Plays a recorded setter step by step (the paper's setter replay), then stands still."""

    name = "setter-replay"

    def __init__(self, episode: EpisodeReader) -> None:
        table = episode.table([f"setter.{k}" for k in ("move", "look", "grab", "say")])
        self.moves = table.column("setter.move").to_numpy()
        self.looks = np.stack([np.asarray(v, np.float32) for v in table.column("setter.look").to_pylist()])
        self.grabs = table.column("setter.grab").to_numpy(zero_copy_only=False)
        self.says = table.column("setter.say").to_pylist()
        self.t = 0

    def __len__(self) -> int:
        return len(self.moves)

    def act(self, observation, scene) -> AvatarAction | None:
        """Returns the recorded action of this step (None after the recording ends)."""
        t, self.t = self.t, self.t + 1
        if t >= len(self.moves):
            return None
        look = (float(self.looks[t][0]), float(self.looks[t][1]))
        return AvatarAction(
            move=int(self.moves[t]), look=look, grab=bool(self.grabs[t]), say=self.says[t] or ""
        )


class _ExpertLabels:
    """A scripted expert solver watching the agent's states; its words are smeared one per step."""

    def __init__(self, rng: np.random.Generator) -> None:
        from sim.scripted import ScriptedSolver, SolverConfig

        config = SolverConfig(noise_probability=0.0, glance_probability=0.0)
        self.solver = ScriptedSolver(rng, config)
        self.words: list[str] = []

    def reset(self) -> None:
        self.solver.reset()
        self.words = []

    def label(self, observation, scene) -> tuple[int, tuple[float, float], bool, int]:
        action = AvatarAction.parse(self.solver.act(observation, scene))
        self.words.extend(action.say.split())
        word = language.word_id(self.words.pop(0)) if self.words else PAD_ID
        return action.move, action.look, action.grab, word


class _Room:
    """One room of an online actor: its world, the agent as solver (and as setter, or a replayed setter),
    the DAgger expert, and the solver steps recorded since the last unroll was cut."""

    def __init__(self, config: ActorConfig, index: int, agent: Agent, demonstrations: list) -> None:
        from sim import Playroom, SimConfig

        self.config, self.demonstrations = config, demonstrations
        # Room 0 is seeded as the one-room actor always was; the others from their index.
        seq = np.random.SeedSequence([config.seed, 0x5E77E5] + ([index] if index else []))
        self.rng = np.random.default_rng(seq)
        self.world = Playroom(SimConfig())
        self.solver = Policy(agent, seed=config.seed, condense_noops=None)
        self.setter_policy = Policy(agent, seed=config.seed + 1, condense_noops=None)
        self.expert = _ExpertLabels(np.random.default_rng(seq.spawn(1)[0])) if config.dagger else None
        self.steps: list[dict] = []
        self.episode_return = 0.0
        self.new_episode()

    def new_episode(self) -> None:
        from sim.prompts import sample_prompt
        from sim.sampling import sample_room

        seed = int(self.rng.integers(2**31 - 1))
        if self.config.setter_replay:
            episode = self.demonstrations[int(self.rng.integers(len(self.demonstrations)))]
            self.observations = self.world.reset(RoomSpec.from_json(episode.start.roomspec_json))
            self.setter = SetterReplay(episode)
            self.limit = min(len(self.setter), self.config.episode_steps)
        else:
            self.observations = self.world.reset(sample_room(seed))
            self.setter_policy.reset(prompt=sample_prompt(self.rng).text, seed=seed)
            self.setter = self.setter_policy
            self.limit = self.config.episode_steps
        self.solver.reset(seed=seed + 1)
        if self.expert is not None:
            self.expert.reset()
        self.episode_step = 0


class OnlineActor:
    """An interactive (or setter-replay) actor: `envs` rooms, the agent as solver, the reward model."""

    def __init__(
        self,
        config: ActorConfig,
        agent: Agent,
        reward_model: Discriminator,
        demonstrations: list[EpisodeReader] | None = None,
    ) -> None:
        if config.setter_replay and not demonstrations:
            raise ValueError("ActorConfig.setter_replay: needs demonstrations (recorded episodes) to replay")
        self.config, self.agent = config, agent
        self.reward_model = RewardModel(reward_model)
        self.rooms = [_Room(config, i, agent, demonstrations or []) for i in range(config.envs)]
        self.ready: list[dict[str, np.ndarray]] = []
        self.episodes = 0
        self.returns: list[float] = []

    @property
    def world(self):
        """The first room's world."""
        return self.rooms[0].world

    def set_weights(self, agent: dict[str, torch.Tensor], reward_model: dict[str, torch.Tensor]) -> None:
        """Loads new parameters (at the start of an unroll, as the paper's actors sync)."""
        self.agent.load_state_dict(agent)
        self.reward_model.model.load_state_dict(reward_model)

    def _step(self) -> None:
        """Plays one step in every room, the agent's rows in one forward; records each solver's step."""
        rooms = self.rooms
        scenes = [room.world.scene(room.observations) for room in rooms]
        setters = [room for room in rooms if room.setter is room.setter_policy]
        policies = [room.solver for room in rooms] + [room.setter_policy for room in setters]
        observations = [room.observations["solver"] for room in rooms]
        observations += [room.observations["setter"] for room in setters]
        actions, batch = step_batch(policies, observations)
        log_prob = action_log_prob(batch.heads)[:, 0]
        setter_actions = dict(zip(map(id, setters), actions[len(rooms) :], strict=True))
        for row, (room, scene) in enumerate(zip(rooms, scenes, strict=True)):
            record = {k: getattr(batch.inputs, k)[row, 0].numpy() for k in INPUT_KEYS}
            record.update({k: getattr(batch.heads.actions, k)[row, 0].numpy() for k in ACTION_KEYS})
            record["behaviour_log_prob"] = np.float32(log_prob[row])
            record["h"], record["c"] = batch.state.h[row].numpy(), batch.state.c[row].numpy()
            if room.expert is not None:
                move, look, grab, word = room.expert.label(room.observations["solver"], scene)
                record.update(
                    expert_move=np.int64(move),
                    expert_look=np.asarray(look, np.float32),
                    expert_grab=np.bool_(grab),
                    expert_word=np.int64(word),
                )
            room.steps.append(record)
            if id(room) in setter_actions:
                setter_action = setter_actions[id(room)]
            else:
                setter_action = room.setter.act(room.observations["setter"], scene)
            room.observations = room.world.step({"setter": setter_action, "solver": actions[row]})
            room.episode_step += 1
            if room.episode_step >= room.limit:
                self.episodes += 1
                room.new_episode()

    def unroll(self) -> dict[str, np.ndarray]:
        """Returns the next unroll of T + 1 solver steps, rewards filled in; every room plays T steps
        whenever none is left, so `envs` unrolls come from each round."""
        if not self.ready:
            T = self.config.unroll
            while len(self.rooms[0].steps) < T + 1:
                self._step()
            self.ready = [self._cut(room) for room in self.rooms]
        return self.ready.pop(0)

    def _cut(self, room: _Room) -> dict[str, np.ndarray]:
        T = self.config.unroll
        steps, room.steps = room.steps, room.steps[T:]  # the bootstrap step starts the next unroll
        out = {k: np.stack([s[k] for s in steps]) for k in steps[0]}
        for k in (*ACTION_KEYS, "behaviour_log_prob") + tuple(k for k in out if k.startswith("expert_")):
            out[k] = out[k][:T]
        out["h"], out["c"] = steps[0]["h"], steps[0]["c"]
        rewards = self.reward_model.rewards(disc_inputs(_to_torch(out, batch=True), T))[0].numpy()
        out["reward"] = rewards.astype(np.float32)
        for first, reward in zip(out["first"][:T], rewards, strict=True):
            if first and room.episode_return:
                self.returns.append(room.episode_return)
                room.episode_return = 0.0
            room.episode_return += float(reward)
        return out

    def close(self) -> None:
        for room in self.rooms:
            room.world.close()


def _to_torch(unroll: dict[str, np.ndarray], batch: bool = False) -> dict[str, torch.Tensor]:
    return {
        k: torch.from_numpy(np.asarray(v))[None] if batch else torch.from_numpy(np.asarray(v))
        for k, v in unroll.items()
    }


class OnlineBatch(NamedTuple):
    """A (B, T + 1) batch of online solver unrolls as tensors."""

    inputs: AgentInputs
    """(B, T + 1, ...): the last step is the bootstrap observation."""
    actions: AgentActions
    """(B, T, ...)."""
    behaviour_log_prob: torch.Tensor
    """float (B, T)."""
    reward: torch.Tensor
    """float (B, T)."""
    state: AgentState
    """The LSTM state before the first step, (B, layers, H)."""
    expert: AgentActions | None
    """DAgger labels (B, T, ...) or None."""


def stack_unrolls(unrolls: list[dict[str, np.ndarray]]) -> OnlineBatch:
    """Stacks online unrolls (from `OnlineActor.unroll`) into a batch."""
    s = {k: torch.from_numpy(np.stack([u[k] for u in unrolls])) for k in unrolls[0]}
    expert = None
    if "expert_move" in s:
        expert = actions_from_arrays(s["expert_move"], s["expert_look"], s["expert_grab"], s["expert_word"])
    return OnlineBatch(
        inputs=AgentInputs(**{k: s[k] for k in INPUT_KEYS}),
        actions=AgentActions(**{k: s[k] for k in ACTION_KEYS}),
        behaviour_log_prob=s["behaviour_log_prob"],
        reward=s["reward"],
        state=AgentState(s["h"], s["c"]),
        expert=expert,
    )


def disc_inputs(tensors: dict[str, torch.Tensor] | AgentInputs, length: int | None = None) -> DiscInputs:
    """Returns the discriminator's view (rgb, other, previous word, first) of agent inputs, first `length` steps."""
    get = tensors.__getitem__ if isinstance(tensors, dict) else lambda k: getattr(tensors, k)
    cut = slice(None, length)
    return DiscInputs(*(get(k)[:, cut] for k in ("rgb", "other", "prev_word", "first")))


def _pad_actions(actions: AgentActions) -> AgentActions:
    """Appends one no-op step, so the bootstrap step can be scored with the rest (and then ignored)."""
    return AgentActions(*(torch.cat([a, torch.zeros_like(a[:, :1])], 1) for a in actions))


@dataclass(frozen=True)
class LearnerConfig:
    """Loss weights of the agent learner."""

    bc: bool = True
    """Use the BC batch (False: the paper's G·A, GAIL alone)."""
    rl: bool = True
    """Use the RL batch (False: BC alone, through the same code path)."""
    gamma: float = GAMMA
    """Discount (paper: 0.9)."""
    entropy_cost: float = ENTROPY_COST
    """Entropy scale (paper: 1e-5)."""
    rl_weight: float = 1.0
    """Weight of the V-trace losses against the BC total (the paper adds them)."""


def value_at_chance(gamma: float) -> float:
    """Returns the discounted return of a reward model at chance (D = 1/2, r = -ln(1 - D) = ln 2 every step)."""
    if not 0.0 < gamma < 1.0:
        raise ValueError(f"gamma: {gamma!r}; the return at chance is finite only for gamma in (0, 1)")
    return math.log(2.0) / (1.0 - gamma)


def start_value_at_chance(agent: Agent, gamma: float) -> None:
    """Makes the value head output `value_at_chance(gamma)` for every input (last layer's weights zero).

    BC never trains the value head, so a BC policy's baseline is 0 while the GAIL reward starts at ln 2 a
    step: every early advantage is then about +ln 2 / (1 - gamma), and V-trace raises the probability of
    whatever the agent happened to sample. Starting the baseline at the return of a reward model at chance
    makes those first advantages 0 (beyond the paper, which trains from scratch; `GailTrainConfig.value_at_chance`).
    """
    last = agent.heads.value[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.fill_(value_at_chance(gamma))


def agent_learner_step(
    agent: Agent,
    optimizer: torch.optim.Optimizer,
    config: LearnerConfig,
    bc: Batch | None,
    online: OnlineBatch | None,
) -> dict[str, float]:
    """One agent update: BC (+ LM, OV) on demonstration unrolls, V-trace on online solver unrolls, and DAgger
    BC on the online unrolls' expert labels when present. Returns every term."""
    total, terms = torch.zeros(()), {}
    if config.bc and bc is not None:
        losses = compute_losses(agent, bc, agent.initial_state(bc.valid.shape[0]))
        total = total + losses.total
        terms.update({k: v for k, v in losses.terms.items() if k != "total"})
    T = online.reward.shape[1] if online is not None else 0
    if config.rl and online is not None:
        output = agent(online.inputs, online.state)
        heads = agent.policy(output, online.inputs, _pad_actions(online.actions))
        target = action_log_prob(heads)[:, :T].T  # [T, B]
        first = online.inputs.first.T  # [T + 1, B]
        rl = actor_critic_losses(
            target_log_prob=target,
            behaviour_log_prob=online.behaviour_log_prob.T,
            entropy=action_entropy(heads)[:, :T].T,
            values=heads.value[:, :T].T,
            bootstrap_value=heads.value[:, T],
            rewards=online.reward.T,
            discounts=discounts_from_first(first[:T], first[T], config.gamma),
            valid=torch.ones_like(target, dtype=torch.bool),
            entropy_cost=config.entropy_cost,
        )
        total = total + config.rl_weight * rl.total
        terms.update(
            {"rl/policy_gradient": rl.policy_gradient, "rl/baseline": rl.baseline, "rl/entropy": rl.entropy}
        )
        terms["rl/reward"] = online.reward.mean()
        terms["rl/log_rho"] = (target.detach() - online.behaviour_log_prob.T).mean()
    if online is not None and online.expert is not None:
        cut = AgentInputs(*(x[:, :T] for x in online.inputs))
        labelled = Batch(
            inputs=cut, actions=online.expert, valid=torch.ones_like(online.reward, dtype=torch.bool)
        )
        nll = behavioural_cloning(agent, agent(cut, online.state), labelled)
        dagger = agent.config.motor_weight * sum(nll[k] for k in MOTOR_TERMS)
        dagger = dagger + agent.config.language_weight * sum(nll[k] for k in LANGUAGE_TERMS)
        total = total + dagger
        terms["dagger/bc"] = dagger
    terms["total"] = total
    optimizer.zero_grad(set_to_none=True)
    if total.requires_grad:
        total.backward()
        optimizer.step()
    return {k: float(v.detach()) if torch.is_tensor(v) else float(v) for k, v in terms.items()}


def reward_learner_step(
    model: Discriminator,
    optimizer: torch.optim.Optimizer,
    demo: Batch,
    online: OnlineBatch,
    generator: torch.Generator,
) -> dict[str, float]:
    """One reward-model update: LM on the demonstration batch, GAIL on it (positives) and the agent's batch."""
    T = online.reward.shape[1]
    losses = discriminator_losses(
        model,
        disc_inputs(demo.inputs),
        demo.valid,
        disc_inputs(online.inputs, T),
        torch.ones_like(online.reward, dtype=torch.bool),
        generator,
    )
    optimizer.zero_grad(set_to_none=True)
    losses.total.backward()
    optimizer.step()
    return {f"rm/{k}": float(v.detach()) for k, v in losses.terms.items()}
