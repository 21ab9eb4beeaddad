"""Losses: each falls on a tiny overfit batch, LM sits at chance without signal and learns with it, the
total carries the paper's weights, and Object-in-View targets are labelled truthfully."""

from __future__ import annotations

import math

import pytest
import torch

from training.agent.bench import random_batch
from training.agent.configuration import TINY, make_config
from training.agent.inputs import AgentInputs
from training.agent.losses import Batch, behavioural_cloning, compute_losses, object_in_view_targets
from training.agent.modeling import Agent

B, T = 4, 3


def _train(agent, batches, term, steps, lr=3e-3):
    optimiser = torch.optim.Adam(agent.parameters(), lr=lr, betas=(0.0, 0.999))  # paper's betas
    values = []
    for step in range(steps):
        batch = batches(step)
        losses = compute_losses(agent, batch, agent.initial_state(batch.valid.shape[0]))
        optimiser.zero_grad()
        losses.terms[term].backward()
        optimiser.step()
        values.append(float(losses.terms[term].detach()))
    return values


@pytest.mark.parametrize("term", ["bc/motor", "bc/language", "lm", "ov"])
def test_each_loss_falls_on_a_tiny_overfit_batch(term):
    torch.manual_seed(0)
    agent = Agent(TINY)
    batch = random_batch(TINY, B, T, torch.Generator().manual_seed(2))
    batch = batch._replace(
        inputs=batch.inputs._replace(prompt=torch.zeros_like(batch.inputs.prompt))
    )  # solvers
    values = _train(agent, lambda _: batch, term, steps=40)
    assert values[-1] < 0.7 * values[0], (term, values[0], values[-1])


def test_total_carries_the_papers_weights():
    torch.manual_seed(0)
    agent = Agent(TINY)
    batch = random_batch(TINY, B, T, torch.Generator().manual_seed(3))
    terms = compute_losses(agent, batch, agent.initial_state(B)).terms
    expected = terms["bc/motor"] + 50 * terms["bc/language"] + 1 * terms["lm"] + 20 * terms["ov"]
    torch.testing.assert_close(terms["total"], expected)
    parts = ("look_noop", "look", "key_noop", "move", "grab")
    torch.testing.assert_close(terms["bc/motor"], sum(terms[f"bc/{p}"] for p in parts))
    plain = Agent(make_config("tiny", "B"))
    assert {"lm", "ov"}.isdisjoint(compute_losses(plain, batch, plain.initial_state(B)).terms)


def test_vetoed_components_add_nothing():
    torch.manual_seed(0)
    agent = Agent(TINY)
    batch = random_batch(TINY, B, T, torch.Generator().manual_seed(4))
    silent = batch.actions._replace(
        look_op=torch.zeros(B, T, dtype=torch.bool),
        look=torch.zeros(B, T, 2),
        lang_op=torch.zeros(B, T, dtype=torch.bool),
        word=torch.zeros(B, T, dtype=torch.long),
    )
    with torch.no_grad():
        output = agent(batch.inputs, agent.initial_state(B))
        terms = behavioural_cloning(agent, output, batch._replace(actions=silent))
    assert float(terms["look"]) == 0.0 and float(terms["word"]) == 0.0
    assert float(terms["lang_noop"]) > 0


COLOURS = torch.tensor([[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0]], dtype=torch.uint8)


def _colour_batches(informative: bool, batch: int = 16, seed: int = 0):
    """Solid-colour views; the instruction names the colour (informative) or is drawn independently."""
    g = torch.Generator().manual_seed(seed)

    def make(_step):
        base = random_batch(TINY, batch, 1, g)
        colour = torch.randint(0, 4, (batch,), generator=g)
        said = colour if informative else torch.randint(0, 4, (batch,), generator=g)
        rgb = COLOURS[colour][:, None, None, None, :].expand(batch, 1, TINY.image_height, TINY.image_width, 3)
        other = torch.zeros(batch, 1, TINY.text_tokens, dtype=torch.long)
        other[:, 0, 0] = 10 + said
        inputs = AgentInputs(
            rgb=rgb.contiguous(),
            prompt=torch.zeros_like(base.inputs.prompt),
            other=other,
            prev_word=torch.zeros_like(base.inputs.prev_word),
            step_features=base.inputs.step_features,
            spoke=base.inputs.spoke,
            first=torch.ones_like(base.inputs.first),
        )
        return Batch(inputs=inputs, actions=base.actions, valid=base.valid, ov=base.ov)

    return make


def _held_out_lm(agent, informative):
    batches = _colour_batches(informative, batch=64, seed=99)
    with torch.no_grad():
        values = [
            float(compute_losses(agent, batches(i), agent.initial_state(64)).terms["lm"]) for i in range(3)
        ]
    return sum(values) / len(values)


def test_language_matching_is_chance_without_signal_and_learns_with_it():
    torch.manual_seed(0)
    fresh = Agent(TINY)
    assert abs(_held_out_lm(fresh, informative=True) - math.log(2)) < 0.02  # random features: chance
    torch.manual_seed(0)
    uninformed = Agent(TINY)
    _train(uninformed, _colour_batches(informative=False), "lm", steps=60, lr=5e-3)
    torch.manual_seed(0)
    informed = Agent(TINY)
    _train(informed, _colour_batches(informative=True), "lm", steps=60, lr=5e-3)
    assert _held_out_lm(uninformed, informative=False) > 0.6  # nothing to learn: stays near ln 2 = 0.69
    assert _held_out_lm(informed, informative=True) < 0.45


def test_object_in_view_targets_are_truthful():
    g = torch.Generator().manual_seed(0)
    visible = torch.full((64, 5, 4, 2), -1, dtype=torch.long)
    visible[:, :, 0] = torch.tensor([20, 30])
    visible[:, :, 1] = torch.tensor([21, 31])
    visible[:, 4] = -1  # nothing in view at the last step
    candidates = torch.tensor([[20, 30], [22, 32], [23, 33], [24, 34]])
    ov = object_in_view_targets(visible, candidates, g)
    in_view = (ov.pair == torch.tensor([20, 30])).all(-1) | (ov.pair == torch.tensor([21, 31])).all(-1)
    assert torch.equal(ov.label, in_view & (torch.arange(5) < 4))
    assert 0.4 < ov.label[:, :4].float().mean() < 0.8  # about half positive (+ lucky candidates)
    assert not ov.label[:, 4].any()
