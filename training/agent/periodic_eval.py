"""What the BC trainer measures every `eval_every` steps, besides its training losses.

Three kinds of numbers (issue 6, item 3), all written into the run's `metrics.jsonl` line of that step:

- `val/...`: the BC log-likelihood terms (and LM/OV) on held-out episodes, no gradient, the whole held-out
  set in fixed order with a fixed Object-in-View generator, so two evaluations of the same weights agree.
- `probe/<kind>`: success rates of the checkpoint on a small run of the paper's scripted probe tasks
  (`training.probe_eval.run_probes`, seeded per episode).
- `setter/...`: for setter runs, the automated setter metrics (`training.setter_metrics`) of the checkpoint
  playing setter in the held-out episodes' rooms with their prompts, beside the recorded (scripted) setter's.

Everything here runs under `torch.random.fork_rng`, so evaluating never moves the training RNG: a run that
evaluates resumes bit-identically, and gives the same weights as one that does not.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from training.agent.data import UnrollDataset, collate, to_device
from training.agent.losses import compute_losses
from training.agent.modeling import Agent

VALIDATION_SEED = 20_211_210
"""Seeds the Object-in-View pairs of validation batches (any fixed value; never the training seed)."""

MASKED_TERMS = ("lm", "ov", "referent", "view_map")
"""Terms averaged over a per-batch mask that can be empty (then `compute_losses` reports exactly 0)."""


def validation_losses(agent: Agent, dataset: UnrollDataset, batch_size: int) -> dict[str, float]:
    """Returns every loss term averaged over the held-out unrolls (weighted by valid steps), as `val/...`."""
    was_training = agent.training
    agent.eval()
    totals: dict[str, float] = {}
    weights: dict[str, float] = {}
    generator = torch.Generator().manual_seed(VALIDATION_SEED)
    with torch.random.fork_rng(devices=[]), torch.no_grad():
        for start in range(0, len(dataset), batch_size):
            items = [dataset[i] for i in range(start, min(start + batch_size, len(dataset)))]
            batch = to_device(collate(items, dataset.candidates, generator), agent.cls.device)
            losses = compute_losses(agent, batch, agent.initial_state(len(items)))
            steps = float(batch.valid.sum())
            for key, value in losses.terms.items():
                value = float(value)
                if key in MASKED_TERMS and value == 0.0:
                    continue  # no step of this batch had an LM pair / OV target: its mean is a placeholder 0
                totals[key] = totals.get(key, 0.0) + value * steps
                weights[key] = weights.get(key, 0.0) + steps
    agent.train(was_training)
    return {f"val/{k}": round(v / max(weights[k], 1.0), 6) for k, v in totals.items()}


def probe_success(
    checkpoint: str | Path, episodes: int, seed: int, workers: int = 1, kinds: Sequence[str] | None = None
) -> dict[str, float]:
    """Returns `probe/<kind>` success rates of a checkpoint over `episodes` episodes per probe kind."""
    from training.probe_eval import PROBE_KINDS, run_probes, summarise

    with torch.random.fork_rng(devices=[]):
        results = run_probes(
            str(checkpoint), episodes, seed, workers=workers, kinds=kinds or PROBE_KINDS, progress=False
        )
    summary = summarise(results, str(checkpoint))
    out = {f"probe/{kind}": row["success"] for kind, row in summary["tasks"].items()}
    out["probe/mean"] = round(float(np.mean(list(out.values()))), 4)
    return out


def setter_comparison(
    checkpoint: str | Path, episodes: Sequence, seed: int, max_steps: int = 300
) -> dict[str, float]:
    """Returns `setter/agent/...` and `setter/recorded/...` metrics on held-out setter episodes.

    The checkpoint plays setter (with the episode's prompt) in each held-out episode's room beside a
    no-op solver until it has spoken once or `max_steps` pass; the recorded setter's utterances are the
    reference. Metrics come from `training.setter_metrics.setter_metrics`.
    """
    from sim.players import IdlePlayer
    from sim.room_spec import RoomSpec
    from sim.world import Playroom, SimConfig
    from training.policies import load_policy
    from training.rollout import run_episode
    from training.setter_metrics import from_recording, from_transcript, setter_metrics

    agent_rows, recorded_rows = [], []
    with torch.random.fork_rng(devices=[]):
        world = Playroom(SimConfig(rendered_roles=("setter",)))
        for index, episode in enumerate(episodes):
            spec = RoomSpec.from_json(episode.start.roomspec_json)
            recorded_rows.append(from_recording(episode))
            setter = load_policy(str(checkpoint), seed=seed * 1_000_003 + index)
            setter.reset(prompt=episode.start.prompt)
            observations = world.reset(spec)

            def spoke(scene, world=world):  # the episode ends once the setter has said something
                return any(who == "setter" for _, who, _ in world.transcript), False, None

            outcome = run_episode(
                world, {"setter": setter, "solver": IdlePlayer()}, max_steps, spoke, observations=observations
            )
            agent_rows.append(from_transcript(spec, outcome.transcript))
    out = {f"setter/agent/{k}": v for k, v in setter_metrics(agent_rows).items()}
    out.update({f"setter/recorded/{k}": v for k, v in setter_metrics(recorded_rows).items()})
    return out
