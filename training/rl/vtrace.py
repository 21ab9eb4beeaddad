"""V-trace off-policy returns and the actor-critic losses built on them (IMPALA, Espeholt et al. 2018).

Paper, appendix "Reinforcement Learning": the agent learns by IMPALA from trajectories sent to the learner
as [T, B] (time-major; T the unroll length, B the batch), with a value-function baseline from the agent's
value head and a small entropy loss; appendix hyperparameter table: discount gamma = 0.9, entropy scale
1e-5. The clipping thresholds are IMPALA's defaults, rho_bar = c_bar = rho_bar_pg = 1 (the paper gives
none). Everything here is time-major, float, and free of the agent: `vtrace` takes log-ratios, rewards,
values and discounts; `actor_critic_losses` turns them into the three loss terms.

Policy heads: "Both the movement and language policy shared the same rewards and value function V_theta.
The returns R_t for each policy head were computed independently using the respective off-policy
corrections" (same appendix). Log-ratios may therefore carry a trailing head axis, [T, B, H]: each head h
gets its own clipped rho^h_s and c^h_s, its own targets v^h_s and policy-gradient advantages, over the
rewards, values and discounts all heads share. Which action components form a head is the caller's
(`training.rl.interactive.POLICY_HEADS`); [T, B] log-ratios are one head, the whole action's ratio.

Episode ends inside an unroll: `discounts[t]` must be 0 where step t is the last of its episode, so that
neither the bootstrap `v(x_{t+1})` nor the recursion's `v_{s+1} - V(x_{s+1})` carries value from the next
episode back across the boundary (the leak fixed in pytorch/rl #4210, where a done flag zeroed only part of
the recursion). `discounts_from_first` builds them from the `first` flags the unrolls carry.
"""

from __future__ import annotations

from typing import NamedTuple

import torch

GAMMA = 0.9
"""Agent discount factor (appendix "Reinforcement Learning", hyperparameter table: gamma 0.9)."""
ENTROPY_COST = 1e-5
"""Scale of the entropy term (hyperparameter table: epsilon 1e-5)."""
BASELINE_COST = 0.5
"""Weight of the value loss 0.5 (vs - V)^2 (IMPALA's; the paper gives none)."""
RHO_BAR = 1.0
"""Truncation of the importance weights in the value targets (IMPALA's default)."""
C_BAR = 1.0
"""Truncation of the trace coefficients c_s (IMPALA's default)."""
RHO_BAR_PG = 1.0
"""Truncation of the importance weights in the policy-gradient advantage (IMPALA's default)."""


class VTrace(NamedTuple):
    """V-trace targets, [T, B] (or [T, B, H]: one per policy head, as the log-ratios were given)."""

    vs: torch.Tensor
    """Value targets v_s."""
    pg_advantages: torch.Tensor
    """rho_s (r_s + gamma_s v_{s+1} - V(x_s)): the policy-gradient advantages."""
    clipped_rhos: torch.Tensor
    """min(rho_bar, rho_s): the truncated importance weights of the value targets."""


def discounts_from_first(first: torch.Tensor, bootstrap_first: torch.Tensor, gamma: float = GAMMA):
    """Returns float [T, B] discounts: gamma, and 0 at every step whose successor begins a new episode.

    `first` bool [T, B] marks episode starts inside the unroll; `bootstrap_first` bool [B] says whether the
    step after the unroll (the bootstrap observation) begins a new episode.
    """
    next_first = torch.cat([first[1:], bootstrap_first.unsqueeze(0)], 0)  # [T, B]
    return gamma * (~next_first).to(torch.float32)


@torch.no_grad()
def vtrace(
    log_rhos: torch.Tensor,
    rewards: torch.Tensor,
    values: torch.Tensor,
    bootstrap_value: torch.Tensor,
    discounts: torch.Tensor,
    rho_bar: float = RHO_BAR,
    c_bar: float = C_BAR,
    rho_bar_pg: float = RHO_BAR_PG,
) -> VTrace:
    """Returns V-trace targets (IMPALA, eq. 1 and section 4.2).

    log_rhos [T, B]: log pi(a_s|x_s) - log mu(a_s|x_s) (target minus behaviour), or [T, B, H] with one
    log-ratio per policy head; rewards, values and discounts [T, B]; bootstrap_value [B]: V(x_T). The heads
    share rewards, values and discounts; each runs its own recursion with its own rho and c (the module
    docstring). With log_rhos = 0 this is the n-step bootstrapped return to the unroll's end (or to the
    episode's end, where a discount is 0).
    """
    heads = log_rhos.dim() == rewards.dim() + 1
    if (log_rhos.shape[:-1] if heads else log_rhos.shape) != rewards.shape:
        raise ValueError(
            f"vtrace: log_rhos {tuple(log_rhos.shape)}; need rewards' {tuple(rewards.shape)} ([T, B]) or "
            "that with a trailing policy-head axis ([T, B, H])"
        )
    if heads:  # broadcast the shared terms over the head axis
        rewards, values, discounts = (
            x.unsqueeze(-1).expand_as(log_rhos) for x in (rewards, values, discounts)
        )
        bootstrap_value = bootstrap_value.unsqueeze(-1).expand(log_rhos.shape[1:])  # [B, H]
    rhos = log_rhos.exp()
    clipped_rhos = rhos.clamp(max=rho_bar)
    cs = rhos.clamp(max=c_bar)
    values_next = torch.cat([values[1:], bootstrap_value.unsqueeze(0)], 0)  # V(x_{s+1}) [T, B]
    deltas = clipped_rhos * (rewards + discounts * values_next - values)
    acc = torch.zeros_like(bootstrap_value)
    corrections = []
    for t in reversed(range(len(deltas))):  # v_s - V(x_s) = delta_s + gamma_s c_s (v_{s+1} - V(x_{s+1}))
        acc = deltas[t] + discounts[t] * cs[t] * acc
        corrections.append(acc)
    vs = torch.stack(corrections[::-1], 0) + values
    vs_next = torch.cat([vs[1:], bootstrap_value.unsqueeze(0)], 0)
    pg_advantages = rhos.clamp(max=rho_bar_pg) * (rewards + discounts * vs_next - values)
    return VTrace(vs=vs, pg_advantages=pg_advantages, clipped_rhos=clipped_rhos)


class ActorCriticLosses(NamedTuple):
    """The three V-trace loss terms (each a mean over valid steps) and their weighted sum."""

    total: torch.Tensor
    policy_gradient: torch.Tensor
    baseline: torch.Tensor
    entropy: torch.Tensor
    """The mean entropy itself (its loss term is -ENTROPY_COST times this)."""
    clipped: torch.Tensor
    """float (H,) (or a scalar for [T, B] log-probs): the fraction of valid steps whose rho exceeds rho_bar,
    per policy head (a diagnostic; no gradient)."""


def actor_critic_losses(
    target_log_prob: torch.Tensor,
    behaviour_log_prob: torch.Tensor,
    entropy: torch.Tensor,
    values: torch.Tensor,
    bootstrap_value: torch.Tensor,
    rewards: torch.Tensor,
    discounts: torch.Tensor,
    valid: torch.Tensor,
    entropy_cost: float = ENTROPY_COST,
    baseline_cost: float = BASELINE_COST,
) -> ActorCriticLosses:
    """Returns the policy-gradient, baseline and entropy losses of one [T, B] batch of trajectories.

    target_log_prob [T, B]: the learner's log pi of the actions taken (with gradient); behaviour_log_prob
    [T, B]: the actor's log mu of them; or both [T, B, H], one per policy head, each head's part of the
    action's log-probability. entropy [T, B] (with gradient); values [T, B] (with gradient) and
    bootstrap_value [B]; valid bool [T, B] (False on padding). Averaged over valid steps, as the BC terms
    are (`training.agent.losses`).

    With heads, the policy gradient sums each head's advantage times its log-probability (a head is
    credited through its own corrections, appendix "Reinforcement Learning"), and the value is fitted to
    every head's targets, the mean of their squared errors: the paper shares one V_theta but does not say
    how it is fitted to two returns (ours). With one head, either form is IMPALA's loss.
    """
    log_rhos = target_log_prob.detach() - behaviour_log_prob
    targets = vtrace(log_rhos, rewards, values.detach(), bootstrap_value.detach(), discounts)
    mask = valid.to(values.dtype)
    count = mask.sum().clamp(min=1.0)
    heads = target_log_prob.dim() == values.dim() + 1
    head_mask = mask.unsqueeze(-1) if heads else mask  # [T, B, 1] or [T, B]
    value_column = values.unsqueeze(-1) if heads else values
    head_count = target_log_prob.shape[-1] if heads else 1
    policy_gradient = -(targets.pg_advantages * target_log_prob * head_mask).sum() / count
    baseline = (0.5 * (targets.vs - value_column).square() * head_mask).sum() / (count * head_count)
    mean_entropy = (entropy * mask).sum() / count
    total = policy_gradient + baseline_cost * baseline - entropy_cost * mean_entropy
    over = (log_rhos.exp() > RHO_BAR).to(values.dtype) * head_mask
    clipped = over.sum(dim=(0, 1)) / count if heads else over.sum() / count
    return ActorCriticLosses(total, policy_gradient, baseline, mean_entropy, clipped.detach())
