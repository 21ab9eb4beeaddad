"""Interactive training: the agent as setter and solver in one room, setter replay, and the two learner steps.

Paper, section "Interactive Training" and appendices "GAIL and Interactive Training" / "Distributed Training
Infrastructure". One model is instantiated twice in a room: as the setter (with a prompt drawn among all 18,
weighted by the paper's per-combination episode counts: `sim.prompts.sample_prompt`; `ActorConfig.setter_prompts`
restricts them) and as the solver. With setter replay the room and the setter's actions come step by step from a recorded
demonstration instead. Only the solver's trajectory is kept: the reward model scores it (reward
r_t = -ln(1 - D_t) of observation t) and the agent learns from it by V-trace, each policy head with its
own importance ratios (`POLICY_HEADS`, `LearnerConfig.vtrace_ratios`).

The agent acts at 15 Hz as the paper's GAIL agent does (`ActorConfig.action_repeat`, appendix "GAIL Data
Processing"): one agent step holds its action for `action_repeat` observation steps of the world, by the
rules of `training.rl.action_repeat`; a replayed setter still plays its recording at 30 Hz, one recorded
step per observation step. The unrolls are in agent steps.

`OnlineActor.unroll()` returns T + 1 solver steps as numpy arrays (`UNROLL_KEYS`): IMPALA's layout, where the
last step is the bootstrap observation and also the first step of the next unroll; the LSTM state before
the first step is stored with it, so the learner re-runs the agent from where the actor was, and so are the
discriminator's inputs of the steps before it (`context_*`, `DiscriminatorConfig.carry_history`), so its
buffer reaches back across the unroll start. Inputs are recorded as the acting `Policy` built them
(`step_batch` returns each step's network inputs and heads), so acting and learning read the same rules.
An actor may play several rooms side by side (`ActorConfig.envs`), all their agent steps in one batched
forward. With `dagger`, a scripted expert solver (`sim.scripted`, noise off) watches the agent's own states
and its actions become BC labels there (DAgger; impossible with human data).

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
from training.agent.heads import HeadOutput, action_entropy, action_log_prob
from training.agent.inputs import PAD_ID, AgentActions, AgentInputs, actions_from_arrays
from training.agent.losses import LANGUAGE_TERMS, MOTOR_TERMS, Batch, behavioural_cloning, compute_losses
from training.agent.modeling import Agent, AgentState
from training.agent.policy import Policy, step_batch
from training.rl.action_repeat import held, with_heard
from training.rl.config import VTRACE_RATIOS
from training.rl.discriminator import (
    CONTEXT_FIELDS,
    DiscContext,
    DiscInputs,
    Discriminator,
    RewardModel,
    discriminator_losses,
)
from training.rl.vtrace import ENTROPY_COST, GAMMA, actor_critic_losses, discounts_from_first

INPUT_KEYS = ("rgb", "prompt", "other", "prev_word", "step_features", "spoke", "first")
ACTION_KEYS = ("look_op", "look", "key_op", "move", "grab", "lang_op", "word")
CONTEXT_KEYS = tuple(f"context_{k}" for k in CONTEXT_FIELDS)
"""An unroll's discriminator context: the C steps before it (`DiscContext`), C = `context_steps`."""
UNROLL_KEYS = (
    *INPUT_KEYS,
    *ACTION_KEYS,
    "behaviour_log_prob",
    "behaviour_log_prob_heads",
    "reward",
    "h",
    "c",
    *CONTEXT_KEYS,
)
"""An online unroll: inputs (T + 1, ...), actions, behaviour log-prob (T,) and per policy head (T, 2),
reward (T, ...), state (layers, H), discriminator context (C, ...); with DAgger also `expert_move`,
`expert_look`, `expert_grab`, `expert_word` (T, ...)."""

POLICY_HEADS: dict[str, tuple[str, ...]] = {
    "movement": ("look_noop", "look", "key_noop", "move", "grab"),
    "language": ("lang_noop", "word"),
}
"""The policy heads V-trace corrects one by one, as groups of the action's components (`ACTION_COMPONENTS`).

The paper names two: "Both the movement and language policy ... shared the same rewards and value function
V_theta. The returns R_t for each policy head were computed independently using the respective off-policy
corrections" (appendix "Reinforcement Learning"), and its appendix "Outputs" has two policies each vetoed
by its own no-op: the "aggregate motor policy, which produced actions for movement, looking, and grabbing",
and the language policy. So the movement head is the motor no-ops, the look's levels, move and grab, and
the language head is its no-op and the word; a ratio per component (each look level, move, grab) would be
finer than the two policies the paper names. A head's ratio is that of its components given what came
before them in the autoregressive order (the language no-op reads the motor choices), so the two ratios
multiply to the whole action's (`vtrace_ratios: joint`)."""


def head_log_probs(heads: HeadOutput) -> torch.Tensor:
    """Returns float (B, T, len(POLICY_HEADS)): each policy head's part of log pi(a_t | s_t), in
    `POLICY_HEADS` order; they sum to `action_log_prob`."""
    return torch.stack([sum(heads.log_prob[c] for c in group) for group in POLICY_HEADS.values()], -1)


@dataclass(frozen=True)
class ActorConfig:
    """What an online actor plays."""

    unroll: int = 50
    """Steps per unroll T (paper: 50)."""
    episode_steps: int = 900
    """Observation steps before an interactive episode ends (30 s; the paper's limit is 120 s, shortened so a
    CPU actor finishes episodes); a replayed episode also ends with its recording, unless
    `replay_ends_with_recording` is False."""
    setter_replay: bool = False
    """Replay a demonstration's room and setter actions instead of running the agent as setter."""
    dagger: bool = False
    """Label the agent's own solver states with a scripted expert's actions."""
    dagger_answers: str = "word"
    """How the expert words its answers (`GailTrainConfig.dagger_answers`)."""
    dagger_answer_until_said: bool = False
    """The expert labels its answer again on every step until the agent has said it
    (`GailTrainConfig.dagger_answer_until_said`); False: once, when its plan answers."""
    dagger_fetch: str = "walk-then-aim"
    """How the expert gets an object it is to pick up (`GailTrainConfig.dagger_fetch`)."""
    replay_ends_with_recording: bool = True
    """A replayed episode ends with its recording (True) or runs to `episode_steps`, the replayed setter silent
    after its recording (`GailTrainConfig.replay_ends_with_recording`)."""
    condense_noops: int | None = None
    """Idle steps in a row the solver's memory takes in (`Policy.condense_noops`): None, every step, each
    recorded; a number, as the agent plays live and in the probes, and the steps it condenses away are left
    out of the unrolls (as `recordings.unroll.condense_noops` leaves them out of demonstrations), so rooms
    fill their unrolls at different paces (`GailTrainConfig.online_condense_noops`)."""
    seed: int = 0
    """Seeds rooms, prompts, demonstration choice and the agent's sampling."""
    envs: int = 1
    """Rooms the actor plays side by side: every agent step of all of them (solvers and agent setters) is
    one batched forward (`training.agent.policy.step_batch`), and each T steps give `envs` unrolls.
    Batch-1 inference is most of an actor's step on a CPU. The paper's online actors play 4 environments
    each (appendix "Actors")."""
    action_repeat: int = 2
    """Observation steps each agent step's action is held for (solver and agent setter): 2 is the paper's
    15 Hz (appendix "GAIL Data Processing"); 1 acts every step. `unroll` counts agent steps,
    `episode_steps` observation steps."""
    setter_prompts: tuple[str, ...] | None = None
    """Prompts the agent setter draws among (the paper's weights among them); None: all 18 (`sim.prompts`)."""

    def __post_init__(self) -> None:
        for name in ("unroll", "episode_steps", "envs", "action_repeat"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"ActorConfig.{name}: {value!r}; need a positive integer")
        n = self.condense_noops
        if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
            raise ValueError(f"ActorConfig.condense_noops: {n!r}; need None or a positive integer")
        if self.setter_prompts is not None:
            from sim.prompts import PROMPTS

            unknown = [p for p in self.setter_prompts if p not in PROMPTS]
            if unknown or not self.setter_prompts:
                raise ValueError(
                    f"ActorConfig.setter_prompts: {self.setter_prompts!r}; need some of {list(PROMPTS)} or None"
                )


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
    """A scripted expert solver watching the agent's states; its words are smeared one per step.

    The expert's plan says its answer once, as in a demonstration, and is then done, whether or not the
    agent answered. With `until_said` it labels the answer again, word by word, on every step from then
    until the agent has said all of its words (the transcript's solver utterances since the expert
    answered) or a new instruction comes."""

    def __init__(
        self,
        rng: np.random.Generator,
        answers: str = "word",
        until_said: bool = False,
        fetch: str = "walk-then-aim",
    ) -> None:
        from sim.scripted import ScriptedSolver, SolverConfig

        config = SolverConfig(noise_probability=0.0, glance_probability=0.0, answer_form=answers, fetch=fetch)
        self.solver = ScriptedSolver(rng, config)
        self.until_said = until_said
        self.reset()

    def reset(self) -> None:
        self.solver.reset()
        self.words: list[str] = []
        self.answer: tuple[int, str] | None = None  # (step, text) of the expert's last utterance
        self.instruction = None

    def _agent_said(self, scene) -> bool:
        step, text = self.answer
        said = set()
        for at, who, words in scene.transcript:
            if at >= step and who == self.solver.role:
                said.update(words.split())
        return set(text.split()) <= said

    def label(self, observation, scene) -> tuple[int, tuple[float, float], bool, int]:
        action = AvatarAction.parse(self.solver.act(observation, scene))
        if self.solver.instruction is not self.instruction:  # a new instruction: a new answer, if any
            self.instruction, self.answer = self.solver.instruction, None
        if action.say:
            self.answer = (scene.step, action.say)
        elif self.until_said and self.answer and not self.words and not self._agent_said(scene):
            self.words.extend(self.answer[1].split())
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
        self.solver = Policy(agent, seed=config.seed, condense_noops=config.condense_noops)
        self.setter_policy = Policy(agent, seed=config.seed + 1, condense_noops=None)
        self.expert = (
            _ExpertLabels(
                np.random.default_rng(seq.spawn(1)[0]),
                config.dagger_answers,
                config.dagger_answer_until_said,
                config.dagger_fetch,
            )
            if config.dagger
            else None
        )
        self.steps: list[dict] = []
        self.context: dict[str, np.ndarray] | None = None
        """The discriminator's inputs of the steps before `steps[0]` (`context_tail`), once one is cut."""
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
            self.limit = self.config.episode_steps
            if self.config.replay_ends_with_recording:
                self.limit = min(len(self.setter), self.limit)
        else:
            self.observations = self.world.reset(sample_room(seed))
            choice = sample_prompt(self.rng, prompts=self.config.setter_prompts)
            self.setter_policy.reset(prompt=choice.text, seed=seed)
            self.setter = self.setter_policy
            self.limit = self.config.episode_steps
        self.solver.reset(seed=seed + 1)
        if self.expert is not None:
            self.expert.reset()
        self.episode_step = 0
        self.heard = {"solver": "", "setter": ""}  # said to each role on held steps since it last acted

    def seen(self, role: str):
        """Returns `role`'s observation as its policy sees it: with what it heard on the held steps."""
        return with_heard(self.observations[role], self.heard[role])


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
        """Plays one agent step in every room, the agent's rows in one forward, then holds the actions for
        `action_repeat` observation steps; records each solver's agent step."""
        rooms = self.rooms
        scenes = [room.world.scene(room.observations) for room in rooms]
        setters = [room for room in rooms if room.setter is room.setter_policy]
        policies = [room.solver for room in rooms] + [room.setter_policy for room in setters]
        observations = [room.seen("solver") for room in rooms]
        observations += [room.seen("setter") for room in setters]
        actions, batch = step_batch(policies, observations)
        log_prob = action_log_prob(batch.heads)[:, 0]
        per_head = head_log_probs(batch.heads)[:, 0]  # (rows, heads)
        setter_actions = dict(zip(map(id, setters), actions[len(rooms) :], strict=True))
        for row, (room, scene) in enumerate(zip(rooms, scenes, strict=True)):
            record = {k: getattr(batch.inputs, k)[row, 0].numpy() for k in INPUT_KEYS}
            record.update({k: getattr(batch.heads.actions, k)[row, 0].numpy() for k in ACTION_KEYS})
            record["behaviour_log_prob"] = np.float32(log_prob[row])
            record["behaviour_log_prob_heads"] = per_head[row].numpy().astype(np.float32)
            record["h"], record["c"] = batch.state.h[row].numpy(), batch.state.c[row].numpy()
            if room.expert is not None:
                move, look, grab, word = room.expert.label(observations[row], scene)
                record.update(
                    expert_move=np.int64(move),
                    expert_look=np.asarray(look, np.float32),
                    expert_grab=np.bool_(grab),
                    expert_word=np.int64(word),
                )
            if room.solver.kept:  # a condensed idle step is not in the unroll (the expert still saw it)
                room.steps.append(record)
            room.heard = {"solver": "", "setter": ""}
            solver_action, agent_setter = actions[row], setter_actions.get(id(room))
            for k in range(self.config.action_repeat):
                if agent_setter is not None:
                    setter_action = agent_setter if k == 0 else held(agent_setter)
                else:  # a replayed setter plays its recording one observation step at a time
                    setter_action = room.setter.act(room.observations["setter"], scene if k == 0 else None)
                solver = solver_action if k == 0 else held(solver_action)
                room.observations = room.world.step({"setter": setter_action, "solver": solver})
                room.episode_step += 1
                if room.episode_step >= room.limit:
                    self.episodes += 1
                    room.new_episode()
                    break
                if k < self.config.action_repeat - 1:  # a held step: keep what each role heard
                    for role in room.heard:
                        room.heard[role] = with_heard(room.observations[role], room.heard[role]).heard

    def unroll(self) -> dict[str, np.ndarray]:
        """Returns the next unroll of T + 1 solver steps, rewards filled in; whenever none is left the rooms
        play on until one has T + 1 recorded steps, and every room that has is cut. Unless `condense_noops` is
        set every step is recorded, so the rooms fill together and `envs` unrolls come from each round."""
        T = self.config.unroll
        while not self.ready:
            self._step()
            self.ready = [self._cut(room) for room in self.rooms if len(room.steps) >= T + 1]
        return self.ready.pop(0)

    def _cut(self, room: _Room) -> dict[str, np.ndarray]:
        T = self.config.unroll
        steps, room.steps = room.steps, room.steps[T:]  # the bootstrap step starts the next unroll
        out = {k: np.stack([s[k] for s in steps]) for k in steps[0]}
        per_step = (*ACTION_KEYS, "behaviour_log_prob", "behaviour_log_prob_heads")
        for k in per_step + tuple(k for k in out if k.startswith("expert_")):
            out[k] = out[k][:T]
        out["h"], out["c"] = steps[0]["h"], steps[0]["c"]
        context = None
        C = self.reward_model.config.context_steps
        if C:
            before = [room.context] if room.context is not None else []
            ours = context_tail(before, C, like=out)
            room.context = context_tail([ours, {k: out[k][:T] for k in DISC_KEYS}], C, like=out)
            out.update({f"context_{k}": v for k, v in ours.items()})
            context = DiscContext(*(torch.from_numpy(ours[k])[None] for k in CONTEXT_FIELDS))
        inputs = disc_inputs(_to_torch({k: out[k] for k in DISC_KEYS}, batch=True), T)
        rewards = self.reward_model.rewards(inputs, context)[0].numpy()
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


DISC_KEYS = ("rgb", "other", "prev_word", "first")
"""The unroll inputs the discriminator reads (`DiscInputs`)."""


def context_tail(pieces: list[dict], steps: int, like: dict) -> dict[str, np.ndarray]:
    """Returns the last `steps` steps of consecutive pieces of discriminator inputs as a context (the
    `CONTEXT_FIELDS` as numpy arrays (steps, ...)), oldest first, padded in front with invalid steps.

    Each piece maps `DISC_KEYS` (and optionally "valid") to arrays or tensors (n, ...), in time order;
    `like` gives the shapes and dtypes of padding (any unroll's arrays)."""
    parts: dict[str, list[np.ndarray]] = {k: [] for k in CONTEXT_FIELDS}
    for piece in pieces:
        n = len(piece["first"])
        for k in DISC_KEYS:
            parts[k].append(np.asarray(piece[k]))
        parts["valid"].append(np.asarray(piece["valid"], bool) if "valid" in piece else np.ones(n, bool))
    have = sum(len(v) for v in parts["first"])
    missing = max(0, steps - have)
    out = {}
    for k in CONTEXT_FIELDS:
        source = np.asarray(like[k] if k != "valid" else like["first"])
        dtype = bool if k in ("first", "valid") else source.dtype
        pad = np.zeros((missing, *source.shape[1:]), dtype)
        joined = np.concatenate([pad, *(np.asarray(v, dtype) for v in parts[k])], 0)
        out[k] = np.ascontiguousarray(joined[len(joined) - steps :])
    return out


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
    behaviour_log_prob_heads: torch.Tensor | None = None
    """float (B, T, len(POLICY_HEADS)): the behaviour log-prob per policy head (None: not recorded)."""
    context: DiscContext | None = None
    """The discriminator's inputs of the steps before each unroll (None: the buffer is cut there)."""


class DemoBatch(NamedTuple):
    """A batch of demonstration unrolls for the reward learner, and the steps before each."""

    batch: Batch
    context: DiscContext | None
    """(B, C, ...): what the unrolls' first buffers reach back to (None: the buffer is cut there)."""


def stack_unrolls(unrolls: list[dict[str, np.ndarray]]) -> OnlineBatch:
    """Stacks online unrolls (from `OnlineActor.unroll`) into a batch."""
    s = {k: torch.from_numpy(np.stack([u[k] for u in unrolls])) for k in unrolls[0]}
    expert = None
    if "expert_move" in s:
        expert = actions_from_arrays(s["expert_move"], s["expert_look"], s["expert_grab"], s["expert_word"])
    context = None
    if CONTEXT_KEYS[0] in s:
        context = DiscContext(*(s[k] for k in CONTEXT_KEYS))
    return OnlineBatch(
        inputs=AgentInputs(**{k: s[k] for k in INPUT_KEYS}),
        actions=AgentActions(**{k: s[k] for k in ACTION_KEYS}),
        behaviour_log_prob=s["behaviour_log_prob"],
        reward=s["reward"],
        state=AgentState(s["h"], s["c"]),
        expert=expert,
        behaviour_log_prob_heads=s.get("behaviour_log_prob_heads"),
        context=context,
    )


def demo_context(items: list[dict], index: int, steps: int) -> dict[str, np.ndarray]:
    """Returns the context (`context_tail`) of item `index` of a list of consecutive unrolls (a
    `training.agent.data.UnrollDataset`'s items, whose episodes continue from one item to the next): the
    last `steps` steps before it, from the items before it."""
    pieces, have, i = [], 0, index
    while have < steps and i > 0:
        i -= 1
        item = items[i]
        pieces.insert(0, {k: item[k] for k in (*DISC_KEYS, "valid")})
        have += len(item["first"])
    return context_tail(pieces, steps, like=items[index])


def stack_contexts(contexts: list[dict[str, np.ndarray]]) -> DiscContext:
    """Stacks `context_tail` contexts into a (B, C, ...) `DiscContext`."""
    return DiscContext(*(torch.from_numpy(np.stack([c[k] for c in contexts])) for k in CONTEXT_FIELDS))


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
    vtrace_ratios: str = "per_head"
    """"per_head": importance ratios, returns and policy-gradient advantages for each `POLICY_HEADS` head,
    over the shared reward and value (paper, appendix "Reinforcement Learning"); "joint": one ratio for the
    whole action, the product of the heads' (ours before issue 29; clipped whenever the product exceeds 1)."""

    bf16: bool = False
    """Forward passes and losses under bfloat16 autocast on the CPU (`RunConfig.precision` resolved); the
    log-probabilities, values and entropies that V-trace reads are cast back to float32 first."""

    def __post_init__(self) -> None:
        if self.vtrace_ratios not in VTRACE_RATIOS:
            raise ValueError(f"LearnerConfig.vtrace_ratios: {self.vtrace_ratios!r}; allowed: {VTRACE_RATIOS}")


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
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=config.bf16):
        total, terms = _agent_losses(agent, config, bc, online)
    optimizer.zero_grad(set_to_none=True)
    if total.requires_grad:
        total.backward()
        optimizer.step()
    return {k: float(v.detach()) if torch.is_tensor(v) else float(v) for k, v in terms.items()}


def _agent_losses(
    agent: Agent, config: LearnerConfig, bc: Batch | None, online: OnlineBatch | None
) -> tuple[torch.Tensor, dict]:
    """`agent_learner_step`'s total loss and its terms."""
    total, terms = torch.zeros(()), {}
    if config.bc and bc is not None:
        losses = compute_losses(agent, bc, agent.initial_state(bc.valid.shape[0]))
        total = total + losses.total
        terms.update({k: v for k, v in losses.terms.items() if k != "total"})
    T = online.reward.shape[1] if online is not None else 0
    if config.rl and online is not None:
        output = agent(online.inputs, online.state)
        heads = agent.policy(output, online.inputs, _pad_actions(online.actions))
        joint = action_log_prob(heads)[:, :T].T.float()  # [T, B]
        if config.vtrace_ratios == "per_head":
            if online.behaviour_log_prob_heads is None:
                raise ValueError(
                    "LearnerConfig.vtrace_ratios: 'per_head' needs unrolls with behaviour_log_prob_heads "
                    "(recorded by OnlineActor); use 'joint' for unrolls without them"
                )
            target = head_log_probs(heads)[:, :T].transpose(0, 1).float()  # [T, B, heads]
            behaviour = online.behaviour_log_prob_heads.transpose(0, 1)
        else:
            target, behaviour = joint, online.behaviour_log_prob.T
        first = online.inputs.first.T  # [T + 1, B]
        rl = actor_critic_losses(
            target_log_prob=target,
            behaviour_log_prob=behaviour,
            entropy=action_entropy(heads)[:, :T].T.float(),
            values=heads.value[:, :T].T.float(),
            bootstrap_value=heads.value[:, T].float(),
            rewards=online.reward.T,
            discounts=discounts_from_first(first[:T], first[T], config.gamma),
            valid=torch.ones_like(joint, dtype=torch.bool),
            entropy_cost=config.entropy_cost,
        )
        total = total + config.rl_weight * rl.total
        terms.update(
            {"rl/policy_gradient": rl.policy_gradient, "rl/baseline": rl.baseline, "rl/entropy": rl.entropy}
        )
        terms["rl/reward"] = online.reward.mean()
        terms["rl/log_rho"] = (joint.detach() - online.behaviour_log_prob.T).mean()
        if config.vtrace_ratios == "per_head":
            log_rhos = (target.detach() - behaviour).mean(dim=(0, 1))
            for h, name in enumerate(POLICY_HEADS):
                terms[f"rl/log_rho_{name}"] = log_rhos[h]
                terms[f"rl/clipped_{name}"] = rl.clipped[h]
        else:
            terms["rl/clipped_joint"] = rl.clipped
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
    return total, terms


def reward_learner_step(
    model: Discriminator,
    optimizer: torch.optim.Optimizer,
    demo: Batch | DemoBatch,
    online: OnlineBatch,
    generator: torch.Generator,
    bf16: bool = False,
) -> dict[str, float]:
    """One reward-model update: LM on the demonstration batch, GAIL on it (positives) and the agent's batch
    (`bf16`: under bfloat16 autocast on the CPU).

    With `DiscriminatorConfig.carry_history` both sides' buffers reach back into the steps before their
    unrolls (a `DemoBatch`'s context and the online unrolls'); a side without a context is cut there."""
    demo, demo_ctx = (demo.batch, demo.context) if isinstance(demo, DemoBatch) else (demo, None)
    if model.config.context_steps and (demo_ctx is None) != (online.context is None):
        raise ValueError(
            "reward_learner_step: a context for one side only (demonstrations "
            f"{'with' if demo_ctx is not None else 'without'}, agent unrolls "
            f"{'with' if online.context is not None else 'without'}); the two sides' buffers must reach "
            "back alike, or the discriminator could tell them apart by their history's length"
        )
    T = online.reward.shape[1]
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        losses = discriminator_losses(
            model,
            disc_inputs(demo.inputs),
            demo.valid,
            disc_inputs(online.inputs, T),
            torch.ones_like(online.reward, dtype=torch.bool),
            generator,
            demo_context=demo_ctx,
            agent_context=online.context,
        )
    optimizer.zero_grad(set_to_none=True)
    losses.total.backward()
    optimizer.step()
    return {f"rm/{k}": float(v.detach()) for k, v in losses.terms.items()}
