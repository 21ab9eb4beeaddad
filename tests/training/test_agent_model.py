"""The agent network: head shapes and dtypes, the hierarchical look code, the tied embedding, memory resets."""

from __future__ import annotations

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from training.agent import look as look_code
from training.agent.bench import random_batch
from training.agent.configuration import PAPER, TINY
from training.agent.modeling import Agent, parameter_count

B, T = 3, 4


@pytest.fixture(scope="module")
def agent():
    torch.manual_seed(0)
    return Agent(TINY)


@pytest.fixture(scope="module")
def batch():
    return random_batch(TINY, B, T, torch.Generator().manual_seed(1))


@settings(max_examples=300, deadline=None)
@given(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_look_code_round_trips_within_the_papers_resolution(dx, dy):
    look = torch.tensor([dx, dy], dtype=torch.float32)
    choices = look_code.encode(look, levels=5)
    assert choices.shape == (5,) and choices.dtype == torch.int64
    assert 0 <= int(choices.min()) and int(choices.max()) <= 8
    back = look_code.decode(choices)
    assert float((back - look).abs().max()) <= 0.01
    assert float((back - look).abs().max()) <= look_code.max_error(5) + 1e-6


def test_look_code_levels_refine_the_first_split():
    # The first choice is the 3x3 square of (-1, 1)^2: column from dx, row from dy.
    corners = torch.tensor([[-0.9, -0.9], [0.0, 0.0], [0.9, -0.9], [-0.9, 0.9], [0.9, 0.9]])
    assert look_code.encode(corners)[:, 0].tolist() == [0, 4, 2, 6, 8]
    assert look_code.decode(torch.full((5,), 4)).tolist() == [0.0, 0.0]  # centre cells: exactly still
    with pytest.raises(ValueError, match="0..8"):
        look_code.decode(torch.tensor([9, 0, 0, 0, 0]))


def test_word_head_uses_the_input_embedding_itself(agent):
    assert agent.heads.word.embedding.weight is agent.embedding.weight
    names = [n for n, p in agent.named_parameters() if p is agent.embedding.weight]
    assert names == ["embedding.weight"]  # counted once


def test_forward_and_heads_shapes_and_dtypes(agent, batch):
    out = agent(batch.inputs, agent.initial_state(B))
    assert out.core.shape == (B, T, TINY.core_size) and out.core.dtype == torch.float32
    assert out.pooled.shape == (B, T, TINY.d_model)
    assert out.state.h.shape == (B, TINY.lstm_layers, TINY.lstm_hidden)
    scored = agent.policy(out, batch.inputs, batch.actions)
    sampled = agent.policy(out, batch.inputs, generator=torch.Generator().manual_seed(0))
    shapes = {
        "look_noop": (B, T, 2),
        "look": (B, T, 5, 9),
        "key_noop": (B, T, 2),
        "move": (B, T, 9),
        "grab": (B, T, 2),
        "lang_noop": (B, T, 2),
        "word": (B, T, TINY.vocab_size),
    }
    for heads in (scored, sampled):
        assert {k: tuple(v.shape) for k, v in heads.logits.items()} == shapes
        assert set(heads.log_prob) == set(shapes)
        for lp in heads.log_prob.values():
            assert lp.shape == (B, T) and torch.isfinite(lp).all() and (lp <= 0).all()
        assert heads.value.shape == (B, T)
    a = sampled.actions
    assert a.look.shape == (B, T, 2) and a.look.dtype == torch.float32 and a.look.abs().max() <= 1
    assert a.move.dtype == torch.int64 and int(a.move.max()) < 9
    for flag in (a.look_op, a.key_op, a.grab, a.lang_op):
        assert flag.dtype == torch.bool and flag.shape == (B, T)
    assert a.word.dtype == torch.int64 and ((a.word != 0) == a.lang_op).all()  # PAD only when silent
    assert (a.look[~a.look_op] == 0).all() and (a.move[~a.key_op] == 0).all()


def test_sampling_is_a_function_of_the_generator_seed(agent, batch):
    out = agent(batch.inputs, agent.initial_state(B))
    draw = [
        agent.policy(out, batch.inputs, generator=torch.Generator().manual_seed(s)).actions for s in (5, 5, 6)
    ]
    assert all(torch.equal(x, y) for x, y in zip(draw[0], draw[1], strict=True))
    assert not all(torch.equal(x, y) for x, y in zip(draw[0], draw[2], strict=True))


def test_sampling_draws_each_choice_at_its_probability_and_never_a_zero_one():
    from training.agent.heads import _choose

    logits = torch.tensor([[-float("inf"), 0.0, 1.0, -float("inf"), 2.0, -1.0]]).expand(50_000, -1)
    choice, log_p = _choose(logits, None, torch.Generator().manual_seed(3))
    expected = torch.softmax(logits[0], -1)
    frequency = torch.bincount(choice, minlength=6).double() / len(choice)
    assert frequency[0] == 0 and frequency[3] == 0  # PAD-like -inf logits are never drawn
    # 50k draws: each frequency is within ~4 standard errors (<= 0.009) of its probability
    torch.testing.assert_close(frequency, expected.double(), rtol=0, atol=0.009)
    torch.testing.assert_close(log_p, torch.log_softmax(logits, -1).gather(-1, choice[:, None])[:, 0])
    one_hot = _choose(torch.tensor([[0.0, -float("inf")], [-float("inf"), 0.0]]), None, None)[0]
    assert one_hot.tolist() == [0, 1]


@torch.no_grad()
def test_first_resets_memory_inside_an_unroll(agent, batch):
    inputs = batch.inputs._replace(first=torch.zeros(B, T, dtype=torch.bool))
    inputs.first[:, 2] = True
    state = agent.initial_state(B)
    state = state._replace(h=torch.randn(state.h.shape), c=torch.randn(state.c.shape))
    whole = agent(inputs, state).core
    tail = agent(type(inputs)(*(x[:, 2:] for x in inputs)), agent.initial_state(B)).core
    torch.testing.assert_close(whole[:, 2:], tail, rtol=0, atol=1e-6)
    carried = agent(inputs, agent.initial_state(B)).core
    assert not torch.allclose(whole[:, :2], carried[:, :2])  # before the reset the state matters


@torch.no_grad()
def test_ablations_zero_their_inputs(batch):
    torch.manual_seed(0)
    blind = Agent(TINY.__class__(**{**TINY.__dict__, "vision_input": False}))
    other_rgb = batch.inputs._replace(rgb=torch.full_like(batch.inputs.rgb, 200))
    state = blind.initial_state(B)
    assert torch.equal(blind(batch.inputs, state).core, blind(other_rgb, state).core)
    deaf = Agent(TINY.__class__(**{**TINY.__dict__, "language_input": False}))
    other_text = batch.inputs._replace(other=torch.full_like(batch.inputs.other, 7))
    assert torch.equal(deaf(batch.inputs, state).core, deaf(other_text, state).core)


def test_paper_parameter_count():
    count = parameter_count(Agent(PAPER))
    assert 30e6 < count < 40e6, (
        count
    )  # 35.8M: ResNet 3.7M, MMT 12.7M, LSTM 6.3M, heads 11.3M (E inside), LM+OV 1.8M
