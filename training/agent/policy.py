"""`Policy`: the agent playing one avatar step by step, and its checkpoint format.

A `Policy` is a `sim.players.Player`: `act(observation, scene)` returns a `sim.AvatarAction`. It keeps
what the network needs between steps: the LSTM state, the prompt's ids (non-empty makes the agent the
setter, paper "Supervised Learning": the role is "revealed by the presence ... of the prompt"), the buffer
of words heard from the other player (`inputs.TextBuffer`), the previous word, the step counters of the
no-op features, and whether it has spoken.

Utterances: the agent emits at most one word per step (the language no-op vetoes the rest), as its BC
targets smear each utterance one word per step. Words are collected and said together as one
`AvatarAction.say` on the first step the language no-op vetoes after them (or once 16 words are pending),
so the other player and the tasks' judges hear whole utterances; the agent itself sees each word the step
after it emits it (`prev_word`).

Idle steps: the BC data condenses every run of no-op steps (no move, look, grab, word or heard text) to
its first two (paper appendix "Data Processing"; `recordings.unroll.condense_noops`), so a trained agent has
never seen a third idle step in a row — its memory and its steps-since-action features (`counts`) always
move on to a step where something happens. The policy does the same in play (`condense_noops=2`): from the
third idle step of a run on, it still samples each step from the memory the run's second step left, but
keeps neither the new memory nor the counters unless the step turns out not to be idle (the agent acts or
hears something). Without this, a solver that waits ~200 steps for its instruction runs its LSTM and its
counters far outside anything it was trained on (measured: it then no-ops for the rest of the episode).
`condense_noops=None` steps the memory every step (RL actors, whose unrolls keep every step).

Repeats (ours, not the paper's): with `say_repeats=False` an utterance that adds no word to what the agent
has said since it last heard the other player ("no" again, "no no" after "no") is not said (its
`AvatarAction.say` is empty; `repeats_held` counts them). The
agent itself is stepped exactly as before: it still sees its words (`prev_word`), only the environment does
not hear the repeat. Demonstrations linger a second after the answer, and a clone answers again and again in
that time (the bundled policy: 27.7 utterances in 10 s after a question, `tools/answer_repeats.py`); live
sessions play with repeats held (`ServerConfig.repeat_utterances`), the probes end at the first answer and
are unaffected.

Sampling uses one seeded `torch.Generator`: the same seed, weights and observations give the same actions.
`act_batch` steps several policies of one agent in one forward (lockstep episodes, rooms of an RL actor),
each drawing from its own generator what it would draw alone.

Checkpoint: a directory with `model.safetensors` (weights; the tied embedding stored once) and
`config.json` (the resolved `AgentConfig`); `checkpoint_sha256` is the SHA-256 of the weights file.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import torch
from safetensors.torch import load_model, save_model

from sim import language
from sim.actions import AvatarAction
from training.agent.configuration import AgentConfig
from training.agent.heads import HeadOutput
from training.agent.inputs import PAD_ID, AgentInputs, TextBuffer, log_step_features
from training.agent.modeling import Agent, AgentState

if TYPE_CHECKING:
    from sim.scene import SceneState
    from sim.world import AvatarObservation

WEIGHTS = "model.safetensors"
CONFIG = "config.json"
LOSS_WEIGHTS = frozenset({"language_weight", "motor_weight", "lm_weight", "ov_weight"})
"""AgentConfig fields that only weigh losses: no parameter depends on them (`init_weights` lets them differ)."""
TRAINING_HEADS = {
    "referent_weight": "referent_head.",
    "view_map_weight": "view_map_mlp.",
    "bearing_weight": "bearing_head.",
}
"""AgentConfig fields that add a training-only head (its parameters' prefix): `init_weights` lets them
differ, and a head the checkpoint lacks starts from its initialisation (acting never reads it)."""


def save_agent(agent: Agent, directory: str | Path) -> str:
    """Writes the agent's weights and config into `directory`; returns the weights' SHA-256."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    save_model(agent, str(out / WEIGHTS))
    (out / CONFIG).write_text(json.dumps(agent.config.to_dict(), indent=1, sort_keys=True), encoding="utf-8")
    return file_sha256(out / WEIGHTS)


def load_agent(directory: str | Path) -> tuple[Agent, str]:
    """Returns the agent saved in `directory` (in eval mode) and its weights' SHA-256."""
    source = Path(directory)
    for name in (WEIGHTS, CONFIG):
        if not (source / name).is_file():
            raise FileNotFoundError(
                f"{source / name}: missing; a checkpoint directory holds {WEIGHTS} and {CONFIG}"
            )
    config = AgentConfig.from_dict(json.loads((source / CONFIG).read_text(encoding="utf-8")))
    agent = Agent(config)
    load_model(agent, str(source / WEIGHTS))
    return agent.eval(), file_sha256(source / WEIGHTS)


def init_weights(agent: Agent, directory: str | Path) -> None:
    """Copies the weights of the checkpoint in `directory` into `agent`.

    A run's `init_from` (fine-tuning, e.g. from the bundled policy): the checkpoint's `AgentConfig` must
    equal the agent's except in the loss weights (`LOSS_WEIGHTS`: a B run may start from a B·A checkpoint,
    the parameters are the same) and the training-only heads (`TRAINING_HEADS`: one the checkpoint lacks
    keeps its initialisation, one only the checkpoint has is left out), or a ValueError names the fields
    that differ.
    """
    source, _ = load_agent(directory)
    mine, theirs = agent.config.to_dict(), source.config.to_dict()
    free = LOSS_WEIGHTS | TRAINING_HEADS.keys()
    differ = sorted(k for k in mine.keys() | theirs.keys() if mine.get(k) != theirs.get(k) and k not in free)
    if differ:
        raise ValueError(
            f"init_from {directory}: its AgentConfig differs in {differ}; use the preset, variant and "
            "agent overrides it was trained with (only the loss weights and training-only heads may differ)"
        )
    heads = tuple(TRAINING_HEADS.values())
    weights = {k: v for k, v in source.state_dict().items() if k in agent.state_dict()}
    missing, _ = agent.load_state_dict(weights, strict=False)
    untouched = [k for k in missing if not k.startswith(heads)]
    if untouched:
        raise ValueError(f"init_from {directory}: no weights for {untouched}")


def file_sha256(path: str | Path) -> str:
    """Returns the hex SHA-256 of a file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def internals(heads: HeadOutput, row: int = 0) -> dict[str, float | tuple[float, ...]]:
    """Returns one batch row of a step's head outputs as named numbers for viewers.

    "move_probs" (9, in `sim.actions` move order), "grab_prob" (toggle), "look_noop_prob", "key_noop_prob"
    (the motor no-ops) and "lang_noop_prob" (the language no-op; index 0 of a no-op head is "no-op",
    index 1 "act"), and "value". Move and grab are the heads' distributions given the sampled look.
    """

    def probs(name: str) -> torch.Tensor:
        return torch.softmax(heads.logits[name][row, 0].float(), -1)

    out: dict[str, float | tuple[float, ...]] = {
        "move_probs": tuple(float(p) for p in probs("move")),
        "grab_prob": float(probs("grab")[1]),
    }
    for name in ("look_noop", "key_noop", "lang_noop"):
        out[f"{name}_prob"] = float(probs(name)[0])
    out["value"] = float(heads.value[row, 0])
    return out


class Policy:
    """The agent as a player of one avatar; call `reset` at each episode's start."""

    name = "agent"

    def __init__(
        self,
        agent: Agent,
        checkpoint_sha256: str | None = None,
        seed: int = 0,
        prompt: str = "",
        condense_noops: int | None = 2,
        say_repeats: bool = True,
    ) -> None:
        if condense_noops is not None and condense_noops < 1:
            raise ValueError(
                f"Policy.condense_noops: expected None or >= 1 (steps kept), got {condense_noops}"
            )
        self.agent = agent.eval()
        self.condense_noops = condense_noops
        self.say_repeats = say_repeats
        """Whether an utterance that adds no word to those said since the agent last heard the other player
        is said (see "Repeats" above)."""
        self.checkpoint_sha256 = checkpoint_sha256
        self.config = agent.config
        self.generator = torch.Generator()
        self.reset(prompt=prompt, seed=seed)

    @classmethod
    def load(cls, directory: str | Path, seed: int = 0, prompt: str = "") -> Policy:
        """Returns the policy of a checkpoint directory (see `save`)."""
        agent, sha = load_agent(directory)
        return cls(agent, checkpoint_sha256=sha, seed=seed, prompt=prompt)

    def save(self, directory: str | Path) -> str:
        """Writes the weights and the resolved config into `directory`; returns the weights' SHA-256."""
        return save_agent(self.agent, directory)

    def reset(self, prompt: str = "", seed: int | None = None) -> None:
        """Starts an episode: empty memory and buffers, the setter's `prompt` ("" for the solver)."""
        if seed is not None:
            self.generator.manual_seed(seed)
        self.state = self.agent.initial_state(1)
        self.prompt = language.encode(prompt, self.config.text_tokens).astype(np.int64)
        self.heard = TextBuffer(self.config.text_tokens)
        self.prev_word = PAD_ID
        self.counts = np.zeros(self.config.step_features, np.int64)  # steps since look, key, language op
        self.spoke = False
        self.pending: list[int] = []
        self.first = True
        self.idle_run = 0  # idle steps in a row the memory has taken in (see "Idle steps" above)
        self.kept = True
        """Whether the last step was taken into the memory (False: an idle step condensed away, one the
        training data never shows; an online actor leaves those out of its unrolls)."""
        self.said_since_heard: set[str] = set()
        self.repeats_held = 0
        """Utterances not said this episode because `say_repeats` is off and they were repeats."""
        self.last_internals: dict[str, float | tuple[float, ...]] = {}
        """What the heads gave for the last `act` (viewers plot it): see `internals`."""

    def act(self, observation: AvatarObservation, scene: SceneState | None = None) -> AvatarAction:
        """Returns this step's action; `scene` (privileged) is not used."""
        return act_batch([self], [observation])[0]

    def _inputs(self, observation: AvatarObservation) -> tuple[AgentInputs, bool]:
        """Checks an observation and takes in its heard text; returns its batch-1 inputs and whether it
        heard something."""
        config = self.config
        rgb = observation.rgb
        if rgb is None:
            raise ValueError("observation.rgb is None: add this role to SimConfig.rendered_roles")
        if rgb.shape != (config.image_height, config.image_width, 3) or rgb.dtype != np.uint8:
            raise ValueError(
                f"observation.rgb: {rgb.dtype} {rgb.shape}; the agent needs uint8 "
                f"({config.image_height}, {config.image_width}, 3) (SimConfig.view_size)"
            )
        heard = bool(observation.heard)
        if heard:
            self.heard.extend(language.encode(observation.heard, language.MAX_WORDS))
            self.said_since_heard.clear()
        inputs = AgentInputs(
            rgb=torch.from_numpy(np.ascontiguousarray(rgb))[None, None],
            prompt=torch.from_numpy(self.prompt)[None, None],
            other=torch.from_numpy(self.heard.array())[None, None],
            prev_word=torch.tensor([[self.prev_word]]),
            step_features=torch.from_numpy(log_step_features(self.counts))[None, None],
            spoke=torch.tensor([[self.spoke]]),
            first=torch.tensor([[self.first]]),
        )
        return inputs, heard

    def _take(self, heads: HeadOutput, state: AgentState, row: int, heard: bool) -> AvatarAction:
        """Turns row `row` of a step's sampled heads (and the memory `state` after it) into this policy's
        action, keeping the memory and counters unless the step is one the data condenses away."""
        sampled = heads.actions
        self.last_internals = internals(heads, row)
        look_op, key_op, lang_op = (
            bool(getattr(sampled, k)[row, 0]) for k in ("look_op", "key_op", "lang_op")
        )
        move, grab = int(sampled.move[row, 0]) if key_op else 0, bool(sampled.grab[row, 0]) and key_op
        dx, dy = (float(v) for v in sampled.look[row, 0].clamp(-1.0, 1.0)) if look_op else (0.0, 0.0)
        idle = not (move or grab or dx or dy or lang_op or heard)
        if idle and self.condense_noops is not None and self.idle_run >= self.condense_noops:
            # A step the training data never shows: sample from it, remember nothing (pending words were
            # flushed on the run's first step).
            self.kept = False
            return AvatarAction()
        self.kept = True
        self.idle_run = self.idle_run + 1 if idle else 0
        self.state = AgentState(state.h[row : row + 1], state.c[row : row + 1])
        self.first = False
        # The counters count what the environment saw, as `training.agent.data` counts the recorded actions.
        self.counts = np.where([bool(dx or dy), bool(move or grab), lang_op], 0, self.counts + 1)
        word = int(sampled.word[row, 0]) if lang_op else PAD_ID
        self.prev_word = word
        say = ""
        if lang_op:
            self.spoke = True
            self.pending.append(word)
        if self.pending and (not lang_op or len(self.pending) >= self.config.text_tokens):
            say, self.pending = language.decode(self.pending), []
            if say and not self.say_repeats:
                words = set(say.split())
                if words <= self.said_since_heard:
                    say, self.repeats_held = "", self.repeats_held + 1
                else:
                    self.said_since_heard |= words
        return AvatarAction(move=move, look=(dx, dy), grab=grab, say=say)


class BatchStep(NamedTuple):
    """What one `step_batch` fed the network and what its heads gave, one row per policy (B, 1, ...)."""

    inputs: AgentInputs
    state: AgentState
    """The memory before the step (B, layers, H)."""
    heads: HeadOutput


def act_batch(policies: Sequence[Policy], observations: Sequence[AvatarObservation]) -> list[AvatarAction]:
    """Steps several policies of one agent together and returns each one's action.

    One forward pass over the batch; each row samples from its own policy's generator the uniforms it
    would draw alone, so every policy acts as its own `act` would (lockstep play of several episodes, e.g.
    `training.probe_eval`), up to the float error of a batched forward: a sample can differ only where a
    draw falls within that error of a category boundary.
    """
    return step_batch(policies, observations)[0]


@torch.inference_mode()  # no autograd bookkeeping at all: ~1 ms of a ~11 ms step here
def step_batch(
    policies: Sequence[Policy], observations: Sequence[AvatarObservation]
) -> tuple[list[AvatarAction], BatchStep | None]:
    """`act_batch`, also returning the batch's network inputs, memory and heads (online RL actors record
    them; None for no policies)."""
    if len(policies) != len(observations):
        raise ValueError(f"act_batch: {len(policies)} policies but {len(observations)} observations")
    if not policies:
        return [], None
    agent = policies[0].agent
    if any(policy.agent is not agent for policy in policies):
        raise ValueError("act_batch: the policies must share one Agent (load_policy's policies do)")
    if len(set(map(id, policies))) != len(policies):
        raise ValueError("act_batch: a policy appears twice; each row is one policy's step")
    rows = [policy._inputs(obs) for policy, obs in zip(policies, observations, strict=True)]
    if len(rows) == 1:
        inputs = rows[0][0]
        state = policies[0].state
        generator: torch.Generator | list[torch.Generator] = policies[0].generator
    else:
        inputs = AgentInputs(*(torch.cat(field) for field in zip(*(r[0] for r in rows), strict=True)))
        state = AgentState(*(torch.cat(field) for field in zip(*(p.state for p in policies), strict=True)))
        generator = [policy.generator for policy in policies]
    output = agent(inputs, state)
    heads = agent.policy(output, inputs, generator=generator)
    actions = [
        policy._take(heads, output.state, row, heard)
        for row, (policy, (_, heard)) in enumerate(zip(policies, rows, strict=True))
    ]
    return actions, BatchStep(inputs, state, heads)
