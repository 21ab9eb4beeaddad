"""The behaviour log-probability of a sampled action is the sum over every component actually sampled, and
re-scoring the sampled actions gives it back (what V-trace's importance weights rely on)."""

from __future__ import annotations

import torch
import torch.nn.functional as F

from training.agent import look as look_code
from training.agent.bench import random_batch
from training.agent.configuration import TINY
from training.agent.heads import ACTION_COMPONENTS, action_entropy, action_log_prob
from training.agent.modeling import Agent


def _sampled(seed=0):
    torch.manual_seed(seed)
    agent = Agent(TINY)
    for p in agent.heads.parameters():  # non-uniform heads, so every component's log-prob matters
        torch.nn.init.normal_(p, std=0.03)
    batch = random_batch(TINY, 4, 8, torch.Generator().manual_seed(seed + 1))
    output = agent(batch.inputs, agent.initial_state(4))
    heads = agent.policy(output, batch.inputs, generator=torch.Generator().manual_seed(seed + 2))
    return agent, batch, output, heads


def _picked(logits, choice):
    return F.log_softmax(logits.float(), -1).gather(-1, choice.unsqueeze(-1)).squeeze(-1)


def test_log_prob_is_the_manual_sum_over_sampled_components():
    _, _, _, heads = _sampled()
    a, logits = heads.actions, heads.logits
    look_levels = look_code.encode(a.look, TINY.look_levels)  # the cells sampled, level by level
    manual = _picked(logits["look_noop"], a.look_op.long())
    manual = manual + _picked(logits["look"], look_levels).sum(-1) * a.look_op
    manual = manual + _picked(logits["key_noop"], a.key_op.long())
    manual = manual + (_picked(logits["move"], a.move) + _picked(logits["grab"], a.grab.long())) * a.key_op
    manual = manual + _picked(logits["lang_noop"], a.lang_op.long())
    word = torch.where(a.lang_op, a.word, torch.ones_like(a.word))
    manual = manual + torch.where(a.lang_op, _picked(logits["word"], word), torch.zeros_like(manual))
    torch.testing.assert_close(action_log_prob(heads), manual)
    assert set(heads.log_prob) == set(ACTION_COMPONENTS)
    assert a.look_op.any() and (~a.look_op).any() and a.key_op.any() and a.lang_op.any()


def test_rescoring_the_sampled_actions_gives_the_same_log_prob():
    agent, batch, output, heads = _sampled(seed=3)
    rescored = agent.policy(output, batch.inputs, heads.actions)
    torch.testing.assert_close(action_log_prob(rescored), action_log_prob(heads))


def test_entropy_is_positive_and_counts_only_acting_components():
    _, _, _, heads = _sampled(seed=4)
    entropy = action_entropy(heads)
    assert entropy.shape == (4, 8) and (entropy > 0).all()
    silent = heads.actions._replace(
        look_op=torch.zeros_like(heads.actions.look_op),
        key_op=torch.zeros_like(heads.actions.key_op),
        lang_op=torch.zeros_like(heads.actions.lang_op),
    )
    only_noops = action_entropy(heads._replace(actions=silent))
    assert (only_noops < entropy).any() and (only_noops <= entropy + 1e-6).all()
    assert float(only_noops.detach().max()) <= 3 * torch.log(torch.tensor(2.0)) + 1e-6  # three binary no-ops
