"""The agent's policy heads: no-ops, look, move, grab, language (tied to the word embedding) and value.

Paper, section "Action Representation" and appendix "Outputs". One step's action factorises
autoregressively (each component conditioned on the core output and on components chosen before it):

    look no-op -> look (5 levels, each conditioned on the previous) -> key no-op -> move -> grab
    -> language no-op -> word

"Key" is the paper's keyboard: the move keys and grab; its no-op and the look's no-op together are the
appendix's motor no-op policy. The no-op heads also read the log-step features; the word head reads the
paper's two bits (the language decision and whether the agent has "already acted in the episode", read as
spoken). Which earlier components each head reads is ours (`PolicyHeads.__init__`: the look and its no-op
feed the key heads, the move feeds grab, all motor choices feed the language no-op, and the word reads only
the two bits): the paper says the policy is autoregressive and names each head's other inputs, but not that
wiring. Every component is always computed (paper: "the motor and language policies always sampled
actions"); a no-op vetoes it, so its log-probability counts only where its no-op head chose to act.

`PolicyHeads.run` is the one code path for both uses: given actions it scores them (teacher forcing, for
BC); without, it samples them from a `torch.Generator`, or from one generator per batch row (`Generators`:
each row then draws exactly the uniforms it would draw alone at batch 1, so lockstep play of several
episodes samples what each episode would sample by itself, up to the float error of a batched forward).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import torch
import torch.nn.functional as F
from torch import nn

from training.agent import look as look_code
from training.agent.configuration import AgentConfig
from training.agent.inputs import PAD_ID, AgentActions

MOVES = 9
"""`len(sim.MOVES)`."""
LOOK_CONDITION = 3
"""(look_op, dx, dy) given to later components."""
KEY_CONDITION = 1 + MOVES + 1
"""(key_op, one-hot move, grab) given to later components."""


Generators = torch.Generator | Sequence[torch.Generator] | None
"""A sampler: one generator for the batch, one per batch row (in row order), or torch's global one."""


def mlp(inputs: int, hidden: int, outputs: int) -> nn.Sequential:
    """Returns a one-hidden-layer ReLU MLP whose last layer starts at zero (uniform policies at init)."""
    net = nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(), nn.Linear(hidden, outputs))
    nn.init.zeros_(net[-1].weight)
    nn.init.zeros_(net[-1].bias)
    return net


class HeadOutput(NamedTuple):
    """What the heads give for a batch of core outputs, (B, T, ...)."""

    actions: AgentActions
    """The scored (teacher-forced) or sampled actions."""
    log_prob: dict[str, torch.Tensor]
    """float (B, T) per component, zero where the component's no-op vetoed it: look_noop, look, key_noop,
    move, grab, lang_noop, word."""
    logits: dict[str, torch.Tensor]
    """Per component: look_noop/key_noop/lang_noop/grab (B, T, 2), look (B, T, levels, 9), move (B, T, 9),
    word (B, T, vocab) with PAD at -inf."""
    value: torch.Tensor
    """float (B, T): the value baseline (for later RL)."""


def _uniform(shape: tuple[int, ...], generator: Generators, like: torch.Tensor) -> torch.Tensor:
    """Returns uniform [0, 1) draws of `shape` (batch rows first) from a `Generators` sampler."""
    if generator is None or isinstance(generator, torch.Generator):
        return torch.rand(shape, generator=generator, dtype=like.dtype, device=like.device)
    rows = len(generator)
    count = math.prod(shape)
    if rows == 0 or count % rows:
        raise ValueError(f"generator: {rows} per-row generators for a batch of shape {shape}")
    per_row = count // rows
    draws = [torch.rand(per_row, generator=g, dtype=like.dtype, device=like.device) for g in generator]
    return torch.cat(draws).view(shape)


def _choose(logits: torch.Tensor, target: torch.Tensor | None, generator: Generators):
    """Returns (choice int64 (...,), log-prob (...,)) of a target, or of a sample when target is None.

    Sampling inverts the cumulative distribution at one uniform draw per choice: the choice is the number
    of cumulative probabilities at or below u * total, so a zero-probability category (PAD's -inf logit) is
    never chosen. It draws from the same distribution as `torch.multinomial` at a fraction of its cost at
    batch 1, where the agent acts (11 draws per step; `multinomial` was ~6% of a step's heads)."""
    log_p = F.log_softmax(logits.float(), dim=-1)  # (..., K)
    if target is None:
        cdf = log_p.detach().exp().cumsum(-1)  # (..., K)
        u = _uniform((*cdf.shape[:-1], 1), generator, cdf)
        target = (cdf <= u * cdf[..., -1:]).sum(-1).clamp_max(cdf.shape[-1] - 1)
    return target, log_p.gather(-1, target.unsqueeze(-1)).squeeze(-1)


class LookHead(nn.Module):
    """An MLP, then a small LSTM that picks one of 9 cells per level, coarse to fine (appendix "Motor
    Policy": "coarse decisions about where to look were gradually refined over 5 steps")."""

    def __init__(self, inputs: int, hidden: int, lstm: int, levels: int) -> None:
        super().__init__()
        self.levels = levels
        self.mlp = nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU())
        self.cell = nn.LSTMCell(hidden + look_code.CHOICES, lstm)
        self.out = nn.Linear(lstm, look_code.CHOICES)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def forward(self, x: torch.Tensor, target: torch.Tensor | None, generator: Generators):
        """Returns (choices (..., L), log-prob (...,), logits (..., L, 9)) for inputs (..., inputs)."""
        lead = x.shape[:-1]
        hidden = self.mlp(x.reshape(-1, x.shape[-1]))  # (N, hidden)
        state = None
        previous = hidden.new_zeros(hidden.shape[0], look_code.CHOICES)  # (N, 9): nothing chosen yet
        choices, log_ps, all_logits = [], [], []
        for level in range(self.levels):
            state = self.cell(torch.cat([hidden, previous], -1), state)
            logits = self.out(state[0])  # (N, 9)
            level_target = None if target is None else target.reshape(-1, self.levels)[:, level]
            choice, log_p = _choose(logits, level_target, generator)
            previous = F.one_hot(choice, look_code.CHOICES).to(hidden.dtype)
            choices.append(choice)
            log_ps.append(log_p)
            all_logits.append(logits)
        return (
            torch.stack(choices, -1).reshape(*lead, self.levels),
            torch.stack(log_ps, -1).sum(-1).reshape(lead),
            torch.stack(all_logits, -2).reshape(*lead, self.levels, look_code.CHOICES),
        )


class WordHead(nn.Module):
    """MLP -> linear to the embedding width -> logits against the shared embedding matrix E (appendix
    "Language Policy": w = softmax(E x))."""

    def __init__(self, inputs: int, hidden: int, embedding: nn.Embedding) -> None:
        super().__init__()
        self.mlp = mlp(inputs, hidden, embedding.embedding_dim)
        self.embedding = embedding  # the same module (and Parameter) as the agent's input embedding

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Returns word logits (..., vocab); PAD is never emitted, so its logit is -inf."""
        logits = F.linear(self.mlp(x), self.embedding.weight)  # (..., V)
        return logits.index_fill(-1, torch.tensor([PAD_ID], device=logits.device), float("-inf"))


class PolicyHeads(nn.Module):
    """Every head of the agent; `run` scores or samples a whole factorised action."""

    def __init__(self, config: AgentConfig, embedding: nn.Embedding) -> None:
        super().__init__()
        core, feats, hidden = config.core_size, config.step_features, config.head_hidden
        self.config = config
        self.look_noop = mlp(core + feats, hidden, 2)
        self.look = LookHead(core, hidden, config.look_lstm, config.look_levels)
        self.key_noop = mlp(core + feats + LOOK_CONDITION, hidden, 2)
        self.move = mlp(core + LOOK_CONDITION, hidden, MOVES)
        self.grab = mlp(core + LOOK_CONDITION + MOVES, hidden, 2)
        self.lang_noop = mlp(core + feats + LOOK_CONDITION + KEY_CONDITION, hidden, 2)
        self.word = WordHead(core + 2, hidden, embedding)
        self.value = mlp(core, hidden, 1)

    def run(
        self,
        core: torch.Tensor,
        step_features: torch.Tensor,
        spoke: torch.Tensor,
        actions: AgentActions | None = None,
        generator: Generators = None,
    ) -> HeadOutput:
        """Scores `actions` (teacher forcing) or, when None, samples them; core (B, T, C)."""
        given = actions is not None
        feats = step_features.to(core.dtype)  # (B, T, F)
        dtype = core.dtype
        log_prob, logits = {}, {}

        def pick(name, head_logits, target):
            logits[name] = head_logits
            choice, lp = _choose(head_logits, target, generator)
            log_prob[name] = lp
            return choice

        # Look: no-op, then the hierarchical cell choices.
        look_op = pick("look_noop", self.look_noop(torch.cat([core, feats], -1)), _long(actions, "look_op"))
        look_target = look_code.encode(actions.look, self.config.look_levels) if given else None
        cells, log_prob["look"], logits["look"] = self.look(core, look_target, generator)
        look_on = look_op.bool()
        look = actions.look if given else look_code.decode(cells)
        look = look * look_on.unsqueeze(-1).to(look.dtype)  # (B, T, 2)
        log_prob["look"] = log_prob["look"] * look_on
        look_cond = torch.cat([look_on.unsqueeze(-1).to(dtype), look.to(dtype)], -1)  # (B, T, 3)

        # Keys: no-op, move, grab.
        key_op = pick(
            "key_noop", self.key_noop(torch.cat([core, feats, look_cond], -1)), _long(actions, "key_op")
        )
        key_on = key_op.bool()
        move = pick("move", self.move(torch.cat([core, look_cond], -1)), _long(actions, "move"))
        move_hot = F.one_hot(move, MOVES).to(dtype)  # (B, T, 9)
        grab = pick("grab", self.grab(torch.cat([core, look_cond, move_hot], -1)), _long(actions, "grab"))
        for name in ("move", "grab"):
            log_prob[name] = log_prob[name] * key_on
        move, grab = move * key_on, grab.bool() & key_on
        key_cond = torch.cat(
            [key_on.unsqueeze(-1).to(dtype), move_hot * key_on.unsqueeze(-1), grab.unsqueeze(-1).to(dtype)],
            -1,
        )  # (B, T, 11)

        # Language: no-op, then one word.
        lang_op = pick(
            "lang_noop",
            self.lang_noop(torch.cat([core, feats, look_cond, key_cond], -1)),
            _long(actions, "lang_op"),
        )
        lang_on = lang_op.bool()
        bits = torch.stack([lang_on.to(dtype), spoke.to(dtype)], -1)  # (B, T, 2)
        word_target = None
        if given:  # a vetoed word's target is PAD, whose log-prob is -inf: score a real id, then mask
            word_target = torch.where(lang_on, actions.word, torch.ones_like(actions.word))
        word = pick("word", self.word(torch.cat([core, bits], -1)), word_target)
        log_prob["word"] = torch.where(lang_on, log_prob["word"], torch.zeros_like(log_prob["word"]))
        word = torch.where(lang_on, word, torch.full_like(word, PAD_ID))

        sampled = AgentActions(
            look_op=look_on, look=look, key_op=key_on, move=move, grab=grab, lang_op=lang_on, word=word
        )
        return HeadOutput(
            actions=actions if given else sampled,
            log_prob=log_prob,
            logits=logits,
            value=self.value(core).squeeze(-1),
        )


def _long(actions: AgentActions | None, name: str) -> torch.Tensor | None:
    return None if actions is None else getattr(actions, name).to(torch.int64)


ACTION_COMPONENTS = ("look_noop", "look", "key_noop", "move", "grab", "lang_noop", "word")
"""Every component of one step's factorised action, in sampling order (the keys of `HeadOutput.log_prob`)."""


def action_log_prob(output: HeadOutput) -> torch.Tensor:
    """Returns float (B, T): log pi(a_t | s_t) of the whole factorised action, summed over its components.

    The no-ops, move, grab, every look level and the word (the look's levels are already summed in
    `log_prob["look"]`); a component vetoed by its no-op adds nothing, as it was not acted on. It gives
    V-trace one importance ratio for the whole action (`vtrace_ratios: joint`, ours); the paper's ratios are
    per policy head, movement and language (appendix "Reinforcement Learning"), whose log-probabilities
    `training.rl.interactive.head_log_probs` gives and which multiply to this one.
    """
    return sum(output.log_prob[name] for name in ACTION_COMPONENTS)


def _entropy(logits: torch.Tensor) -> torch.Tensor:
    log_p = F.log_softmax(logits.float(), dim=-1)
    p = log_p.exp()
    return -(p * torch.where(p > 0, log_p, torch.zeros_like(log_p))).sum(-1)  # PAD's -inf logit adds 0


def action_entropy(output: HeadOutput) -> torch.Tensor:
    """Returns float (B, T): the entropy of the factorised action along the taken path.

    Each component's entropy is conditioned on the components before it as they were taken (the
    autoregressive chain of `PolicyHeads.run`), and counts only where its no-op acted, as in
    `action_log_prob`; the look adds the entropy of each level given the coarser cells taken.
    """
    a, logits = output.actions, output.logits
    entropy = _entropy(logits["look_noop"]) + _entropy(logits["key_noop"]) + _entropy(logits["lang_noop"])
    entropy = entropy + _entropy(logits["look"]).sum(-1) * a.look_op.to(entropy.dtype)
    keys = _entropy(logits["move"]) + _entropy(logits["grab"])
    entropy = entropy + keys * a.key_op.to(entropy.dtype)
    return entropy + _entropy(logits["word"]) * a.lang_op.to(entropy.dtype)
