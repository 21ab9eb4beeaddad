"""GAIL discriminator: paper sizes, seeded augmentation, a buffer that never crosses an episode start, the
reward's sign (expert-like data earns more after a few steps), LM on demonstrations only, exact round trips."""

from __future__ import annotations

import math

import pytest
import torch

from training.agent.configuration import TINY
from training.agent.modeling import Agent
from training.rl.augment import AugmentConfig, augment
from training.rl.discriminator import (
    DiscContext,
    DiscInputs,
    Discriminator,
    RewardModel,
    buffer_windows,
    discriminator_losses,
    load_discriminator,
    reward_from_logit,
    save_discriminator,
    step_inputs,
)
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS, DiscriminatorConfig

TINY_D = DiscriminatorConfig(
    **{**DISCRIMINATOR_PRESETS["tiny"].to_dict(), "image_height": 24, "image_width": 32}
)
"""The tiny preset on 32x24 images: the tests check behaviour, not the paper's resolution."""


def _inputs(b, t, generator, rgb=None, other=None):
    if rgb is None:
        rgb = torch.randint(0, 256, (b, t, 24, 32, 3), generator=generator).to(torch.uint8)
    if other is None:
        other = torch.randint(2, 500, (b, t, 16), generator=generator)
    first = torch.zeros(b, t, dtype=torch.bool)
    first[:, 0] = True
    return DiscInputs(rgb=rgb, other=other, prev_word=torch.zeros(b, t, dtype=torch.long), first=first)


def test_paper_sizes_and_no_parameters_shared_with_the_policy():
    config = DISCRIMINATOR_PRESETS["paper"]
    assert 3 * config.d_model == 768 and config.gail_weight == 0.01
    # e_{t-16}, e_{t-14}, ..., e_t: 9 slots over 17 agent steps, 32 frames on an agent strided by 2.
    assert (config.history, config.history_stride, config.window) == (9, 2, 17)
    assert config.carry_history and config.context_steps == 16
    for name in ("small", "tiny"):  # the CPU presets keep the paper's buffer
        preset = DISCRIMINATOR_PRESETS[name]
        assert (preset.history, preset.history_stride, preset.carry_history) == (9, 2, True)
    assert (config.temporal_layers, config.temporal_heads, config.temporal_d) == (2, 4, 256)
    model, agent = Discriminator(TINY_D), Agent(TINY)
    agent_tensors = {p.data_ptr() for p in agent.parameters()}
    assert agent_tensors.isdisjoint(p.data_ptr() for p in model.parameters())
    out = model(_inputs(2, 3, torch.Generator().manual_seed(0)))
    assert out.logit.shape == (2, 3) and out.embedding.shape == (2, 3, 3 * TINY_D.d_model)


def test_bad_configs_name_the_field():
    with pytest.raises(ValueError, match="temporal_d"):
        DiscriminatorConfig(temporal_d=30, temporal_heads=4)
    with pytest.raises(ValueError, match="unknown fields"):
        DiscriminatorConfig.from_dict({"hidden": 3})
    with pytest.raises(ValueError, match="crop_pixels"):
        AugmentConfig(crop_pixels=-1)
    with pytest.raises(ValueError, match="carry_history"):
        DiscriminatorConfig(carry_history="yes")


def test_augmentation_is_seeded_and_keeps_shape():
    rgb = torch.randint(0, 256, (4, 72, 96, 3), generator=torch.Generator().manual_seed(0)).to(torch.uint8)
    a = augment(rgb, AugmentConfig(), torch.Generator().manual_seed(5))
    b = augment(rgb, AugmentConfig(), torch.Generator().manual_seed(5))
    c = augment(rgb, AugmentConfig(), torch.Generator().manual_seed(6))
    assert a.shape == rgb.shape and a.dtype == torch.uint8
    assert torch.equal(a, b) and not torch.equal(a, c)
    assert not torch.equal(a, rgb)
    identity = augment(rgb, AugmentConfig(operations=0, crop_pixels=0), torch.Generator().manual_seed(5))
    assert (identity.int() - rgb.int()).abs().max() <= 1


def test_the_buffer_is_strided_and_cut_at_episode_starts():
    e = torch.arange(20, dtype=torch.float32).view(1, 20, 1)  # e_t = t
    first = torch.zeros(1, 20, dtype=torch.bool)
    first[0, 10] = True
    windows, present = buffer_windows(e, first, history=8, stride=2)
    assert windows[0, 19, :, 0].tolist() == [0, 0, 0, 11, 13, 15, 17, 19]  # 5-9 are another episode
    assert present[0, 19].tolist() == [False] * 3 + [True] * 5
    assert windows[0, 14, :, 0].tolist() == [0] * 5 + [10, 12, 14]
    assert windows[0, 9, :, 0].tolist() == [0, 0, 0, 1, 3, 5, 7, 9]  # from the unroll's start


def test_reward_is_minus_log_one_minus_d():
    logit = torch.tensor([-30.0, -2.0, 0.0, 3.0, 20.0])
    d = torch.sigmoid(logit.double())
    torch.testing.assert_close(reward_from_logit(logit).double(), -torch.log1p(-d), rtol=1e-5, atol=1e-12)
    assert reward_from_logit(torch.tensor(0.0)) == pytest.approx(math.log(2))


def test_expert_like_data_earns_more_reward_after_a_few_steps():
    # Demonstrations are bright images, the agent's dark: the sign of the reward is pinned by training.
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(1)
    model = Discriminator(TINY_D)
    optimiser = torch.optim.Adam(model.parameters(), lr=3e-3, betas=(0.9, 0.999))
    bright = torch.randint(150, 256, (3, 4, 24, 32, 3), generator=g).to(torch.uint8)
    dark = torch.randint(0, 100, (3, 4, 24, 32, 3), generator=g).to(torch.uint8)
    demo, agent = _inputs(3, 4, g, rgb=bright), _inputs(3, 4, g, rgb=dark)
    valid = torch.ones(3, 4, dtype=torch.bool)
    reward_model = RewardModel(model)
    before = (reward_model.rewards(demo).mean(), reward_model.rewards(agent).mean())
    model.train()
    for _ in range(10):
        losses = discriminator_losses(model, demo, valid, agent, valid, g)
        optimiser.zero_grad()
        (losses.terms["gail"]).backward()
        optimiser.step()
    expert_reward, agent_reward = reward_model.rewards(demo).mean(), reward_model.rewards(agent).mean()
    assert expert_reward > agent_reward + 0.5, (before, expert_reward, agent_reward)
    assert float(losses.terms["d_demo"]) > float(losses.terms["d_agent"])


def test_language_matching_uses_demonstrations_only():
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(2)
    model = Discriminator(TINY_D)
    demo, agent = _inputs(3, 4, g), _inputs(3, 4, g)
    valid = torch.ones(3, 4, dtype=torch.bool)
    a = discriminator_losses(model, demo, valid, agent, valid, torch.Generator().manual_seed(0))
    other_agent = agent._replace(other=torch.randint(2, 500, agent.other.shape, generator=g))
    b = discriminator_losses(model, demo, valid, other_agent, valid, torch.Generator().manual_seed(0))
    torch.testing.assert_close(a.terms["lm"], b.terms["lm"], rtol=0, atol=0)
    torch.testing.assert_close(a.total, a.terms["lm"] + 0.01 * a.terms["gail"])
    plain = Discriminator(DiscriminatorConfig(**{**TINY_D.to_dict(), "lm_weight": 0.0, "augment": False}))
    assert "lm" not in discriminator_losses(plain, demo, valid, agent, valid, g).terms


def test_per_step_reward_matches_the_unroll_reward():
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(3)
    reward_model = RewardModel(Discriminator(TINY_D))
    inputs = _inputs(1, 18, g)
    batched = reward_model.rewards(inputs)[0]
    state, stepped = reward_model.initial_state(), []
    for t in range(18):
        step = DiscInputs(*(x[:, t : t + 1] for x in inputs))
        r, state = reward_model.reward(step, state)
        stepped.append(r)
    torch.testing.assert_close(torch.tensor(stepped), batched, rtol=1e-4, atol=1e-5)
    one = step_inputs(inputs.rgb[0, 3].numpy(), inputs.other[0, 3].numpy(), 0, first=True)
    assert reward_model.reward(one, state)[0] == pytest.approx(
        reward_model.rewards(
            DiscInputs(*(x[:, 3:4] for x in inputs._replace(first=torch.ones(1, 18, dtype=torch.bool))))
        )[0, 0].item(),
        rel=1e-4,
    )


def test_save_and_load_round_trip_exactly(tmp_path):
    torch.manual_seed(0)
    model = Discriminator(TINY_D)
    save_discriminator(model, tmp_path / "rm")
    loaded = load_discriminator(tmp_path / "rm")
    assert loaded.config == model.config
    for (name, x), (_, y) in zip(model.state_dict().items(), loaded.state_dict().items(), strict=True):
        torch.testing.assert_close(y, x, rtol=0, atol=0, msg=name)
    with pytest.raises(FileNotFoundError, match="model.safetensors"):
        load_discriminator(tmp_path)


def test_the_encoder_can_start_from_a_policy_checkpoint(tmp_path):
    from dataclasses import replace

    from safetensors.torch import load_file

    from training.agent.policy import save_agent
    from training.rl.discriminator import ENCODER_PREFIXES, init_from_policy

    torch.manual_seed(0)
    agent = Agent(TINY)
    save_agent(agent, tmp_path / "policy")
    policy = load_file(str(tmp_path / "policy" / "model.safetensors"))
    # Another MMT width than the agent's is refused, naming the tensors and the override.
    with pytest.raises(ValueError, match=r"layers\.0\.mlp\.0\.weight .*mmt_mlp"):
        init_from_policy(Discriminator(replace(TINY_D, mmt_mlp=2 * TINY.mmt_mlp)), tmp_path / "policy")
    torch.manual_seed(1)
    model = Discriminator(TINY_D)  # the tiny presets' encoders match
    before = {k: v.clone() for k, v in model.state_dict().items()}
    copied = init_from_policy(model, tmp_path / "policy")
    after = model.state_dict()
    assert copied and any(n.startswith("resnet.") for n in copied) and "embedding.weight" in copied
    for name, value in after.items():
        if name.startswith(ENCODER_PREFIXES):
            assert name in copied and torch.equal(value, policy[name]), name
        else:  # LM head, temporal transformer, D head: the discriminator's own start
            assert name not in copied and torch.equal(value, before[name]), name
    agent_tensors = {p.data_ptr() for p in agent.parameters()}
    assert agent_tensors.isdisjoint(p.data_ptr() for p in model.parameters())  # a copy, not a share
    with pytest.raises(FileNotFoundError, match="reward_init_from: .*model.safetensors"):
        init_from_policy(model, tmp_path / "nowhere")


def _split(inputs: DiscInputs, at: int, steps: int) -> tuple[DiscContext, DiscInputs]:
    """Returns the context (the `steps` steps before `at`, padded in front) and the unroll from `at`."""
    before = DiscInputs(*(x[:, max(0, at - steps) : at] for x in inputs))
    pad = steps - before.first.shape[1]

    def padded(x):
        return torch.cat([torch.zeros((x.shape[0], pad, *x.shape[2:]), dtype=x.dtype), x], 1)

    valid = padded(torch.ones_like(before.first))
    context = DiscContext(*(padded(x) for x in before), valid=valid)
    return context, DiscInputs(*(x[:, at:] for x in inputs))


@pytest.mark.parametrize("at", [3, 9, 16])
def test_an_episode_split_across_two_unrolls_scores_as_one(at):
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(4)
    model = Discriminator(TINY_D).eval()
    whole = _inputs(2, 24, g)
    first = whole.first.clone()
    first[1, 11] = True  # row 1: a second episode begins at step 11, inside or after the context
    whole = whole._replace(first=first)
    with torch.no_grad():
        expected = model(whole).logit[:, at:]
        context, rest = _split(whole, at, TINY_D.context_steps)
        carried = model(rest, context=context).logit
        cut = model(rest).logit  # no context: the buffer starts again at the unroll's start
    torch.testing.assert_close(carried, expected, rtol=1e-5, atol=1e-5)
    assert not torch.allclose(cut[0, :2], expected[0, :2], atol=1e-4)  # the history matters
    reward_model = RewardModel(model)
    torch.testing.assert_close(
        reward_model.rewards(rest, context), reward_from_logit(expected), rtol=1e-5, atol=1e-5
    )


def test_the_context_is_encoded_without_gradient_and_changes_the_loss():
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(5)
    model = Discriminator(TINY_D).train()
    demo, agent = _inputs(2, 20, g), _inputs(2, 20, g)
    valid = torch.ones(2, 12, dtype=torch.bool)
    (demo_ctx, demo_rest), (agent_ctx, agent_rest) = (
        _split(x, 8, TINY_D.context_steps) for x in (demo, agent)
    )
    calls, integrate = [], model.integrate

    def recording(vision, other, prev_word):  # (steps encoded, gradient on)
        calls.append((vision.shape[1], torch.is_grad_enabled()))
        return integrate(vision, other, prev_word)

    model.integrate = recording
    rgb = demo_ctx.rgb.clone()
    losses = discriminator_losses(
        model, demo_rest, valid, agent_rest, valid, torch.Generator().manual_seed(0), demo_ctx, agent_ctx
    )
    assert torch.equal(demo_ctx.rgb, rgb)  # augmented as a copy, like the unroll's images
    assert sorted(set(calls)) == [(12, True), (TINY_D.context_steps, False)]  # carried state: no gradient
    plain = discriminator_losses(model, demo_rest, valid, agent_rest, valid, torch.Generator().manual_seed(0))
    assert not torch.allclose(losses.terms["gail"], plain.terms["gail"])
    losses.total.backward()
    assert all(p.grad is None or torch.isfinite(p.grad).all() for p in model.parameters())
