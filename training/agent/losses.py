"""The agent's training losses: behavioural cloning and the auxiliary Language Matching and Object-in-View.

Paper, sections "Behavioural Cloning" and "Auxiliary Learning and Regularisation", appendix "Agent
Training" (coefficients from its hyperparameter table):

    L = omega_MOVE * BC(motor) + omega_LANG * BC(language) + omega_LM * LM + omega_OV * OV
    omega_MOVE = 1, omega_LANG = 50, omega_LM = 1, omega_OV = 20

BC is the negative log-likelihood of the demonstrator's factorised action. The paper sums over the unroll
and averages over the batch; we average over valid steps (T times smaller; Adam is nearly invariant to a
constant scale), so a term reads as nats per step. A component vetoed by its no-op target adds nothing,
but still counts in the denominator: the terms add up to the whole action's NLL per step.

Every term is returned separately (`Losses.terms`) for logging.
"""

from __future__ import annotations

from typing import NamedTuple

import torch
import torch.nn.functional as F

from training.agent.inputs import PAD_ID, AgentActions, AgentInputs
from training.agent.modeling import Agent, AgentOutput, AgentState

MOTOR_TERMS = ("look_noop", "look", "key_noop", "move", "grab")
"""BC components weighted by omega_MOVE."""
LANGUAGE_TERMS = ("lang_noop", "word")
"""BC components weighted by omega_LANG."""


class ObjectInView(NamedTuple):
    """One colour-object pair per step and whether it is in view (built by `object_in_view_targets`)."""

    pair: torch.Tensor
    """int64 (B, T, 2): (colour word id, object word id)."""
    label: torch.Tensor
    """bool (B, T): the pair is in view."""
    mask: torch.Tensor
    """bool (B, T): the step has a pair (False where nothing could be proposed)."""
    cells: torch.Tensor | None = None
    """bool (B, T, V): the pair is in view with its centre in visual token V's cell (the Object-in-View
    map, beyond the paper), or None where the data has no object cells."""


class Batch(NamedTuple):
    """A training batch of (B, T) steps."""

    inputs: AgentInputs
    actions: AgentActions
    valid: torch.Tensor
    """bool (B, T): False on padding after the data's end."""
    ov: ObjectInView | None = None
    """Object-in-View targets (None switches the loss off for this batch)."""
    referent: torch.Tensor | None = None
    """int64 (B, T): privileged referent labels (`training.agent.referents`; -1 where there is none), or
    None (the referent loss is off for this batch)."""
    bearing: torch.Tensor | None = None
    """float (B, T, 2): the referent's (yaw, pitch) from the view axis in radians
    (`training.agent.referents.referent_bearings`; NaN where there is none), or None (the bearing loss is
    off for this batch)."""


class Losses(NamedTuple):
    """The weighted total and each term (unweighted) for logging."""

    total: torch.Tensor
    terms: dict[str, torch.Tensor]
    state: AgentState


def _mean(values: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    mask = mask.to(values.dtype)
    return (values * mask).sum() / mask.sum().clamp(min=1.0)


def behavioural_cloning(agent: Agent, output: AgentOutput, batch: Batch) -> dict[str, torch.Tensor]:
    """Returns the NLL per valid step of each action component (paper eq. "loss_bc")."""
    heads = agent.policy(output, batch.inputs, batch.actions)
    return {name: _mean(-log_p, batch.valid) for name, log_p in heads.log_prob.items()}


def language_matching(agent: Agent, output: AgentOutput, batch: Batch) -> torch.Tensor:
    """Returns the LM binary cross-entropy, averaged over real pairs and decoys (ln 2 at chance).

    Paper eq. "langmatch": a classifier on the MMT mean-pool tells whether the other player's text (the
    solver's instruction) comes from the same episode as the vision, against decoys made of the next batch
    element's text (Shift(n) = n + 1 mod B). Only solver steps count (the prompt is empty), and only where
    the decoy text differs from the real one (two empty buffers cannot be told apart).
    """
    inputs = batch.inputs
    decoy_text = inputs.other.roll(-1, dims=0)  # (B, T, 16): element n gets element n+1's text
    _, decoy_pooled = agent.integrate(output.vision, inputs.prompt, decoy_text, inputs.prev_word)
    real = agent.lm_classifier(output.pooled).squeeze(-1)  # (B, T) logits
    decoy = agent.lm_classifier(decoy_pooled).squeeze(-1)
    solver = (inputs.prompt == PAD_ID).all(-1)
    mask = batch.valid & solver & (decoy_text != inputs.other).any(-1)
    loss = F.binary_cross_entropy_with_logits(real, torch.ones_like(real), reduction="none")
    loss = loss + F.binary_cross_entropy_with_logits(decoy, torch.zeros_like(decoy), reduction="none")
    return _mean(loss * 0.5, mask)


def object_in_view(agent: Agent, output: AgentOutput, batch: Batch) -> torch.Tensor:
    """Returns the OV binary cross-entropy: dot(MLP(core), mean(E[colour], E[object])) against in-view."""
    ov = batch.ov
    pair = agent.embedding(ov.pair).mean(-2)  # (B, T, d)
    logit = (agent.ov_mlp(output.core) * pair).sum(-1)  # (B, T)
    loss = F.binary_cross_entropy_with_logits(logit, ov.label.to(logit.dtype), reduction="none")
    return _mean(loss, batch.valid & ov.mask)


def view_map(agent: Agent, output: AgentOutput, batch: Batch) -> torch.Tensor:
    """Returns the Object-in-View map's binary cross-entropy per cell (beyond the paper): the step's
    Object-in-View pair asked of every visual token, dot(MLP(token), mean(E[colour], E[object])) against
    "the pair's centre is in this token's cell and it is seen". On the ResNet's tokens, before the MMT, so
    the encoder learns where named things are and in the words' embedding space."""
    ov = batch.ov
    pair = agent.embedding(ov.pair).mean(-2)  # (B, T, d)
    logit = (agent.view_map_mlp(output.vision) * pair.unsqueeze(2)).sum(-1)  # (B, T, V)
    target = ov.cells.to(logit.dtype)
    loss = F.binary_cross_entropy_with_logits(logit, target, reduction="none").mean(-1)  # (B, T)
    return _mean(loss, batch.valid & ov.mask)


def referent_location(agent: Agent, output: AgentOutput, batch: Batch) -> torch.Tensor:
    """Returns the referent classifier's cross-entropy (nats per labelled step; ln 31 at chance): which
    view cell holds what the instruction names, or that it is out of view (beyond the paper)."""
    logits = agent.referent_head(output.core)  # (B, T, classes)
    labels = batch.referent
    mask = batch.valid & (labels >= 0)
    loss = F.cross_entropy(logits.flatten(0, 1), labels.clamp(min=0).flatten(), reduction="none")
    return _mean(loss.view_as(labels), mask)


def bearing_directions(bearing: torch.Tensor) -> torch.Tensor:
    """Returns unit vectors (..., 3) in camera axes (x right, y up, -z ahead) of (yaw, pitch) (..., 2)."""
    yaw, pitch = bearing.unbind(-1)
    return torch.stack([pitch.cos() * yaw.sin(), pitch.sin(), -pitch.cos() * yaw.cos()], -1)


def referent_bearing(agent: Agent, output: AgentOutput, batch: Batch) -> torch.Tensor:
    """Returns the bearing head's error per labelled step (beyond the paper): the chord between its
    direction (normalised) and the referent's direction from the view axis, 2 sin(angle / 2), which is
    about the angle in radians for small ones (0.35 is 20 degrees) and keeps a gradient there, unlike
    1 - cos."""
    predicted = agent.bearing_head(output.core).float()  # (B, T, 3)
    predicted = predicted / predicted.norm(dim=-1, keepdim=True).clamp(min=1e-6)
    known = ~batch.bearing.isnan().any(-1)  # (B, T)
    target = bearing_directions(torch.nan_to_num(batch.bearing.float()))
    chord = ((predicted - target).square().sum(-1) + 1e-8).sqrt()
    return _mean(chord, batch.valid & known)


def compute_losses(agent: Agent, batch: Batch, state: AgentState) -> Losses:
    """Runs the agent over the batch from `state` and returns the weighted total and every term."""
    config = agent.config
    output = agent(batch.inputs, state)
    terms = {f"bc/{k}": v for k, v in behavioural_cloning(agent, output, batch).items()}
    motor = sum(terms[f"bc/{k}"] for k in MOTOR_TERMS)
    language = sum(terms[f"bc/{k}"] for k in LANGUAGE_TERMS)
    terms["bc/motor"], terms["bc/language"] = motor, language
    total = config.motor_weight * motor + config.language_weight * language
    if config.lm_weight > 0:
        terms["lm"] = language_matching(agent, output, batch)
        total = total + config.lm_weight * terms["lm"]
    if config.ov_weight > 0 and batch.ov is not None:
        terms["ov"] = object_in_view(agent, output, batch)
        total = total + config.ov_weight * terms["ov"]
    if config.view_map_weight > 0 and batch.ov is not None and batch.ov.cells is not None:
        terms["view_map"] = view_map(agent, output, batch)
        total = total + config.view_map_weight * terms["view_map"]
    if config.referent_weight > 0 and batch.referent is not None:
        terms["referent"] = referent_location(agent, output, batch)
        total = total + config.referent_weight * terms["referent"]
    if config.bearing_weight > 0 and batch.bearing is not None:
        terms["bearing"] = referent_bearing(agent, output, batch)
        total = total + config.bearing_weight * terms["bearing"]
    terms["total"] = total
    return Losses(total=total, terms=terms, state=output.state)


def object_in_view_targets(
    visible: torch.Tensor,
    candidates: torch.Tensor,
    generator: torch.Generator,
    visible_cell: torch.Tensor | None = None,
) -> ObjectInView:
    """Proposes one colour-object pair per step: an in-view pair with probability 1/2, else a candidate.

    `visible` int64 (B, T, K, 2): the (colour id, object id) pairs in view, padded with -1 (from the
    privileged visible-objects data); `candidates` int64 (P, 2): every pair the room could hold. The label
    is whether the proposed pair is in view, so a candidate that happens to be visible is labelled so
    (paper, appendix "Object-in-View": "choosing with a 50% probability whether a given step would include
    a colour-object pair that was within view or not"). With `visible_cell` int64 (B, T, K), the view cell
    of each visible pair (-1 unknown: `training.agent.referents.object_cells`), the targets also say which
    cells hold the proposed pair (`cells`, the Object-in-View map); the draws are the same either way.
    """
    b, t, k, _ = visible.shape
    present = visible[..., 0] >= 0  # (B, T, K)
    count = present.sum(-1)  # (B, T)
    want_visible = torch.rand(b, t, generator=generator) < 0.5
    slot = (torch.rand(b, t, generator=generator) * count.clamp(min=1)).long().clamp(max=max(k - 1, 0))
    order = torch.argsort((~present).to(torch.int8), dim=-1, stable=True)  # present slots first
    chosen_visible = visible.gather(2, order.gather(-1, slot.unsqueeze(-1)).unsqueeze(-1).expand(b, t, 1, 2))
    chosen_visible = chosen_visible.squeeze(2)  # (B, T, 2)
    pick = torch.randint(len(candidates), (b, t), generator=generator)
    chosen_candidate = candidates[pick]  # (B, T, 2)
    use_visible = want_visible & (count > 0)
    pair = torch.where(use_visible.unsqueeze(-1), chosen_visible, chosen_candidate)
    match = (visible == pair.unsqueeze(2)).all(-1) & present  # (B, T, K)
    label = match.any(-1)
    cells = None
    if visible_cell is not None:
        from training.agent.referents import GRID

        grid = GRID[0] * GRID[1]
        hit = match & (visible_cell >= 0)
        onehot = F.one_hot(visible_cell.clamp(min=0), grid).bool() & hit.unsqueeze(-1)  # (B, T, K, V)
        cells = onehot.any(2)
    return ObjectInView(pair=pair, label=label, mask=torch.ones_like(label), cells=cells)
