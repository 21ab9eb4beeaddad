"""V-trace: on-policy targets are n-step returns, nothing leaks across an episode end inside an unroll, and
a tiny chain is learned (while a sign error or swapped log-ratios visibly fail)."""

from __future__ import annotations

import pytest
import torch

from training.rl.vtrace import GAMMA, actor_critic_losses, discounts_from_first, vtrace


def _column(*values):
    return torch.tensor(values, dtype=torch.float32).unsqueeze(1)  # [T, 1]


def test_on_policy_vtrace_is_the_n_step_bootstrapped_return():
    rewards, values = _column(1.0, 2.0, 3.0), _column(0.5, 1.0, 1.5)
    bootstrap = torch.tensor([2.0])
    discounts = torch.full((3, 1), GAMMA)
    out = vtrace(torch.zeros(3, 1), rewards, values, bootstrap, discounts)
    # By hand, gamma 0.9: v_2 = 3 + .9*2; v_1 = 2 + .9*3 + .81*2; v_0 = 1 + .9*2 + .81*3 + .729*2.
    torch.testing.assert_close(out.vs, _column(6.688, 6.32, 4.8))
    torch.testing.assert_close(
        out.pg_advantages, _column(1 + 0.9 * 6.32 - 0.5, 2 + 0.9 * 4.8 - 1.0, 4.8 - 1.5)
    )


def test_an_episode_end_inside_the_unroll_does_not_leak_value():
    first = torch.tensor([[True], [False], [True]])  # episode A: steps 0-1; episode B begins at step 2
    discounts = discounts_from_first(first, torch.tensor([False]))
    torch.testing.assert_close(discounts, _column(GAMMA, 0.0, GAMMA))
    rewards, values = _column(1.0, 2.0, 3.0), _column(0.5, 1.0, 1.5)
    out = vtrace(torch.zeros(3, 1), rewards, values, torch.tensor([2.0]), discounts)
    torch.testing.assert_close(out.vs, _column(1 + 0.9 * 2, 2.0, 3 + 0.9 * 2))
    torch.testing.assert_close(out.pg_advantages[:2], _column(1 + 0.9 * 2 - 0.5, 2 - 1.0))
    # Whatever happens in episode B changes nothing in episode A, off-policy too.
    log_rhos = _column(0.3, -0.2, 0.0)
    a = vtrace(log_rhos, rewards, values, torch.tensor([2.0]), discounts)
    b = vtrace(log_rhos, _column(1.0, 2.0, -50.0), _column(0.5, 1.0, 9.0), torch.tensor([-7.0]), discounts)
    torch.testing.assert_close(a.vs[:2], b.vs[:2], rtol=0, atol=0)
    torch.testing.assert_close(a.pg_advantages[:2], b.pg_advantages[:2], rtol=0, atol=0)


def test_bootstrap_is_cut_when_the_next_unroll_starts_an_episode():
    first = torch.tensor([[True, True], [False, False]])
    discounts = discounts_from_first(first, torch.tensor([True, False]))
    torch.testing.assert_close(discounts, torch.tensor([[GAMMA, GAMMA], [0.0, GAMMA]]))


# ------------------------------------------------------------------------------------------ a tiny chain
# State 0: "right" (1) walks to state 1 for nothing, "left" (0) ends the episode with 0.1 at once.
# State 1: "right" ends it with 1.0, "left" with 0. The best policy goes right twice (return 0.9 from state
# 0): learning it needs the bootstrap through state 1's value and the right sign on the policy gradient.


def _chain_step(state, action):
    reward = torch.where(state == 0, torch.where(action == 0, 0.1, 0.0), torch.where(action == 1, 1.0, 0.0))
    done = (state == 1) | (action == 0)
    return reward, done, torch.where(done, torch.zeros_like(state), torch.ones_like(state))


def _train_chain(mode: str, steps: int = 80, T: int = 8, B: int = 16) -> torch.Tensor:
    torch.manual_seed(0)
    logits = torch.zeros(2, 2, requires_grad=True)  # [state, action]
    value = torch.zeros(2, requires_grad=True)
    optimiser = torch.optim.Adam([logits, value], lr=0.1)
    state, first_next = torch.zeros(B, dtype=torch.long), torch.ones(B, dtype=torch.bool)
    generator = torch.Generator().manual_seed(1)
    for _ in range(steps):
        behaviour = logits.detach().clone()  # the actor's copy of the parameters
        states, actions, rewards, firsts, mu = [], [], [], [], []
        for _ in range(T):
            probs = behaviour[state].softmax(-1)
            action = torch.multinomial(probs, 1, generator=generator).squeeze(1)
            reward, done, next_state = _chain_step(state, action)
            states.append(state), actions.append(action), rewards.append(reward), firsts.append(first_next)
            mu.append(probs.log().gather(1, action[:, None]).squeeze(1))
            state, first_next = next_state, done
        S, A = torch.stack(states), torch.stack(actions)  # [T, B]
        log_pi = logits[S].log_softmax(-1)  # [T, B, 2]
        target = log_pi.gather(2, A.unsqueeze(-1)).squeeze(-1)
        entropy = -(log_pi.exp() * log_pi).sum(-1)
        losses = actor_critic_losses(
            target_log_prob=target,
            behaviour_log_prob=torch.stack(mu),
            entropy=entropy,
            values=value[S],
            bootstrap_value=value[state],
            rewards=torch.stack(rewards),
            discounts=discounts_from_first(torch.stack(firsts), first_next),
            valid=torch.ones(T, B, dtype=torch.bool),
        )
        total = losses.total if mode == "right" else -losses.policy_gradient + 0.5 * losses.baseline
        optimiser.zero_grad()
        total.backward()
        optimiser.step()
    return logits.detach().softmax(-1)[:, 1]  # P(right | state)


def test_a_tiny_chain_is_learned():
    p_right = _train_chain("right")
    assert p_right[0] > 0.9 and p_right[1] > 0.9, p_right


def test_a_sign_error_in_the_policy_gradient_fails_to_learn():
    p_right = _train_chain("flipped")
    assert p_right[1] < 0.1, p_right


@pytest.mark.parametrize("swapped", [False, True])
def test_value_targets_follow_the_target_policy_not_the_behaviour(swapped):
    # One-step episodes: a uniform behaviour policy mu; the target policy pi takes the rewarding action
    # with 0.9. V^mu = 0.5, V^pi = 0.9; V-trace with rho_bar = 1 converges between them (above 0.5), while
    # swapped log-ratios (behaviour minus target) drive it below V^mu.
    generator = torch.Generator().manual_seed(0)
    T, B = 1, 4096
    action = torch.randint(0, 2, (T, B), generator=generator)
    rewards = action.float()
    log_pi = torch.where(action == 1, torch.tensor(0.9).log(), torch.tensor(0.1).log())
    log_mu = torch.full((T, B), 0.5).log()
    log_rhos = (log_mu - log_pi) if swapped else (log_pi - log_mu)
    value = torch.tensor(0.5)
    for _ in range(200):  # fixed-point iteration of the baseline onto its V-trace target
        out = vtrace(log_rhos, rewards, value.expand(T, B), torch.zeros(B), torch.zeros(T, B))
        value = out.vs.mean()
    if swapped:
        assert value < 0.45, float(value)
    else:
        assert 0.75 < value < 0.9, float(value)  # min(mu, pi)-weighted: 0.5 / (0.5 + 0.1) = 0.833


# ------------------------------------------------------------------------------------ one ratio per head
def test_per_head_vtrace_matches_a_hand_computed_three_step_case():
    # gamma 0.9, no episode end; r = (1, 0, 2), V = (0.5, 1, 0), V(x_3) = 1. The TD errors are
    # (1 + .9 - .5, 0 + 0 - 1, 2 + .9 - 0) = (1.4, -1, 2.9). Head 0's rhos (2, .5, 1) clip to (1, .5, 1),
    # head 1's (.5, 1, 3) to (.5, 1, 1): each head runs its own recursion over the shared reward and value.
    rhos = torch.tensor([[2.0, 0.5], [0.5, 1.0], [1.0, 3.0]]).unsqueeze(1)  # [T, B=1, H=2]
    out = vtrace(
        rhos.log(), _column(1.0, 0.0, 2.0), _column(0.5, 1.0, 0.0), torch.tensor([1.0]), _column(*[GAMMA] * 3)
    )
    # Head 0: v_2 = 0 + 2.9; v_1 = 1 + (-.5 + .9 * .5 * 2.9) = 1.805; v_0 = .5 + (1.4 + .9 * 1 * .805) = 2.6245.
    # Head 1: v_2 = 2.9; v_1 = 1 + (-1 + .9 * 1 * 2.9) = 2.61; v_0 = .5 + (.5 * 1.4 + .9 * .5 * 1.61) = 1.9245.
    torch.testing.assert_close(out.vs[:, 0], torch.tensor([[2.6245, 1.9245], [1.805, 2.61], [2.9, 2.9]]))
    # Advantages min(1, rho_s) (r_s + gamma v_{s+1} - V(x_s)): head 0 (1 + .9 * 1.805 - .5, .5 * (.9 * 2.9 - 1),
    # 2 + .9), head 1 (.5 * (1 + .9 * 2.61 - .5), .9 * 2.9 - 1, 2 + .9).
    torch.testing.assert_close(
        out.pg_advantages[:, 0], torch.tensor([[2.1245, 1.4245], [0.805, 1.61], [2.9, 2.9]])
    )
    torch.testing.assert_close(out.clipped_rhos[:, 0], torch.tensor([[1.0, 0.5], [0.5, 1.0], [1.0, 1.0]]))


def _impala_reference(rhos, rewards, values, bootstrap, gamma, rho_bar=1.0, c_bar=1.0):
    """v_s = V(x_s) + sum_{t=s}^{T-1} gamma^{t-s} (prod_{i=s}^{t-1} c_i) delta_t V (IMPALA, eq. 1), by loops."""
    T, B = rewards.shape
    next_values = torch.cat([values[1:], bootstrap[None]])
    delta = rhos.clamp(max=rho_bar) * (rewards + gamma * next_values - values)
    cs = rhos.clamp(max=c_bar)
    vs = torch.zeros(T, B, dtype=rewards.dtype)
    for b in range(B):
        for s in range(T):
            total, trace = 0.0, 1.0
            for t in range(s, T):
                total += gamma ** (t - s) * trace * delta[t, b]
                trace *= cs[t, b]
            vs[s, b] = values[s, b] + total
    return vs


def test_each_heads_targets_are_impalas_reference_recursion_with_its_own_ratios():
    g = torch.Generator().manual_seed(0)
    T, B = 7, 3
    log_rhos = torch.randn(T, B, 2, generator=g, dtype=torch.float64)  # both sides of rho_bar = 1
    rewards = torch.randn(T, B, generator=g, dtype=torch.float64)
    values = torch.randn(T, B, generator=g, dtype=torch.float64)
    bootstrap = torch.randn(B, generator=g, dtype=torch.float64)
    discounts = torch.full((T, B), GAMMA, dtype=torch.float64)
    both = vtrace(log_rhos, rewards, values, bootstrap, discounts)
    for head in range(2):
        reference = _impala_reference(log_rhos[..., head].exp(), rewards, values, bootstrap, GAMMA)
        torch.testing.assert_close(both.vs[..., head], reference, rtol=0, atol=1e-12)
        alone = vtrace(log_rhos[..., head], rewards, values, bootstrap, discounts)  # the head on its own
        torch.testing.assert_close(both.vs[..., head], alone.vs, rtol=0, atol=0)
        torch.testing.assert_close(both.pg_advantages[..., head], alone.pg_advantages, rtol=0, atol=0)
    joint = vtrace(log_rhos.sum(-1), rewards, values, bootstrap, discounts)  # one ratio: the product
    assert not torch.allclose(joint.vs, both.vs[..., 0]) and not torch.allclose(joint.vs, both.vs[..., 1])
    with pytest.raises(ValueError, match="log_rhos"):
        vtrace(log_rhos[:, :2], rewards, values, bootstrap, discounts)


def test_per_head_losses_credit_each_head_with_its_own_advantage():
    g = torch.Generator().manual_seed(1)
    T, B = 5, 2
    target = torch.randn(T, B, 2, generator=g).requires_grad_(True)
    behaviour = target.detach() + 0.3 * torch.randn(T, B, 2, generator=g)
    values = torch.randn(T, B, generator=g).requires_grad_(True)
    shared = {
        "entropy": torch.zeros(T, B),
        "bootstrap_value": torch.randn(B, generator=g),
        "rewards": torch.randn(T, B, generator=g),
        "discounts": torch.full((T, B), GAMMA),
        "valid": torch.ones(T, B, dtype=torch.bool),
    }
    losses = actor_critic_losses(target, behaviour, values=values, **shared)
    losses.policy_gradient.backward()
    out = vtrace(
        target.detach() - behaviour,
        shared["rewards"],
        values.detach(),
        shared["bootstrap_value"],
        shared["discounts"],
    )
    torch.testing.assert_close(target.grad, -out.pg_advantages / (T * B))  # d/d log pi^h = -A^h / count
    both_heads = 0.5 * (out.vs - values.detach().unsqueeze(-1)).square().mean()
    torch.testing.assert_close(losses.baseline, both_heads)  # the value fits both heads' targets
    torch.testing.assert_close(losses.clipped, ((target.detach() - behaviour).exp() > 1).float().mean((0, 1)))
    # One head given with a head axis is exactly the [T, B] loss.
    one = actor_critic_losses(target[..., :1].detach(), behaviour[..., :1], values=values.detach(), **shared)
    flat = actor_critic_losses(target[..., 0].detach(), behaviour[..., 0], values=values.detach(), **shared)
    for a, b in zip(one[:4], flat[:4], strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=1e-7)
