"""Training, saving, loading and scoring the evaluation model.

Batches hold equal numbers of successes and failures (appendix "Evaluation models": "we constructed
batches ... by selecting an equal number of successful episodes and unsuccessful episodes"), drawn with
replacement from a seeded generator. The loss is (1 - w) L_EV + w L_ELM (+ the success-frame term when
its head is on). A validation split, by episode, picks the decision threshold with the best balanced
accuracy (the paper: "a threshold determined on a human validation dataset"). A model directory holds
`model.safetensors` and `eval_model.json` (config, threshold, training summary); with `ensemble` > 1 it holds
several members trained on one split whose probabilities are averaged (`modeling.EvalEnsemble`).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from training.evaluation.configuration import EvalModelConfig, preset
from training.evaluation.data import Examples
from training.evaluation.metrics import balanced_accuracy, best_threshold, selection_score
from training.evaluation.modeling import EvalEnsemble, EvalModel, losses

MODEL_FILE = "model.safetensors"
META_FILE = "eval_model.json"
META_FORMAT = "playroom-eval-model"
META_VERSION = 2
"""2: `members` (an ensemble, `ensemble` > 1); version 1 directories (single models) still load."""


@dataclass(frozen=True)
class TrainEvalModelConfig:
    """What `playroom eval model train` trains."""

    data: tuple[str, ...]
    """Example shard files or directories, or recorded session directories (`data.load_examples`)."""
    out: str
    """Model directory to write."""
    preset: str = "small"
    """Model preset (`configuration.PRESETS`)."""
    overrides: dict = field(default_factory=dict)
    """EvalModelConfig fields to override (e.g. {"success_frame_head": True})."""
    steps: int = 400
    """Optimiser steps."""
    batch_size: int = 32
    """Episodes per batch, half successes and half failures (appendix: 32)."""
    lr: float = 1e-3
    """Adam learning rate (appendix grid: 3e-3, 1e-3, 3e-4, 1e-4)."""
    seed: int = 0
    """Seeds the split, the batches, the ELM shuffles and the initial weights (member k of an ensemble:
    seed + k for all but the split)."""
    validation_fraction: float = 0.15
    """Share of episodes held out to choose the threshold."""
    threads: int | None = None
    """torch threads (None: torch's default)."""
    init_from: str | None = None
    """A model directory whose weights start this run (same preset; a fresh optimiser), to train on."""
    agent_vision_from: str | None = None
    """An agent checkpoint directory (`training/policies/default`, a run's `checkpoints/step_N`): its ResNet,
    frozen, becomes the frame encoder (vision "agent", full-resolution frames)."""
    ensemble: int = 1
    """Models to train (seeds seed, seed + 1, ...; one split, seeded by `seed`) whose success probabilities
    are averaged, with the threshold picked on the average (`modeling.EvalEnsemble`). 1: one model."""

    def __post_init__(self) -> None:
        if self.batch_size < 2 or self.batch_size % 2:
            raise ValueError(f"TrainEvalModelConfig.batch_size: {self.batch_size}; need an even number >= 2")
        if self.steps < 1:
            raise ValueError(f"TrainEvalModelConfig.steps: {self.steps}; need at least 1")
        if self.ensemble < 1:
            raise ValueError(f"TrainEvalModelConfig.ensemble: {self.ensemble}; need at least 1 model")
        if not 0.0 < self.validation_fraction < 1.0:
            raise ValueError(
                f"TrainEvalModelConfig.validation_fraction: {self.validation_fraction}; need (0, 1)"
            )


def pool_frames(frames: np.ndarray, factor: int) -> np.ndarray:
    """Returns uint8 (..., H/f, W/f, 3): frames average-pooled by `factor` (done once, to save memory)."""
    if factor == 1:
        return frames
    *lead, h, w, c = frames.shape
    x = frames.reshape(*lead, h // factor, factor, w // factor, factor, c).astype(np.float32)
    return np.round(x.mean(axis=(-4, -2))).astype(np.uint8)


class BalancedBatches:
    """Draws batches of `batch_size` indices, half from the successes and half from the failures."""

    def __init__(self, label: np.ndarray, batch_size: int, rng: np.random.Generator) -> None:
        self.positives = np.nonzero(np.asarray(label, bool))[0]
        self.negatives = np.nonzero(~np.asarray(label, bool))[0]
        if not len(self.positives) or not len(self.negatives):
            raise ValueError(
                f"balanced batches need both classes: {len(self.positives)} successes, "
                f"{len(self.negatives)} failures; add failing episodes (e.g. random or idle solvers)"
            )
        self.half, self.rng = batch_size // 2, rng

    def __next__(self) -> np.ndarray:
        pos = self.rng.choice(self.positives, self.half)
        neg = self.rng.choice(self.negatives, self.half)
        return self.rng.permutation(np.concatenate([pos, neg]))

    def __iter__(self):
        return self


def _batch(examples: Examples, index: np.ndarray) -> tuple[torch.Tensor, ...]:
    return (
        torch.from_numpy(examples.frames[index]),
        torch.from_numpy(examples.instruction[index]),
        torch.from_numpy(examples.answer[index]),
        torch.from_numpy(examples.label[index].astype(np.float32)),
        torch.from_numpy(examples.success_frame[index].astype(np.int64)),
    )


def split(n: int, fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Returns (train, validation) indices of n episodes, shuffled by seed."""
    order = np.random.default_rng([seed, 1]).permutation(n)
    cut = max(1, int(round(n * fraction)))
    return np.sort(order[cut:]), np.sort(order[:cut])


@torch.no_grad()
def predict(model: EvalModel | EvalEnsemble, examples: Examples, batch_size: int = 64) -> np.ndarray:
    """Returns float (N,): the model's success probability of every example."""
    model.eval()
    out = []
    for start in range(0, len(examples), batch_size):
        index = np.arange(start, min(start + batch_size, len(examples)))
        frames, instruction, answer, _, _ = _batch(examples, index)
        out.append(torch.sigmoid(model(frames, instruction, answer)["logit"]).numpy())
    return np.concatenate(out) if out else np.zeros(0)


def train(config: TrainEvalModelConfig, examples: Examples | None = None, progress: bool = True) -> dict:
    """Trains an evaluation model, writes it to `config.out` and returns its training summary."""
    threads = torch.get_num_threads()
    if config.threads:
        torch.set_num_threads(config.threads)
    try:
        return _train(config, examples, progress)
    finally:
        torch.set_num_threads(threads)


def _train(config: TrainEvalModelConfig, examples: Examples | None, progress: bool) -> dict:
    from training.evaluation.data import load_examples

    overrides, agent = dict(config.overrides), None
    if config.agent_vision_from is not None:
        from training.agent.policy import load_agent

        agent, _ = load_agent(config.agent_vision_from)
        overrides |= {"vision": "agent", "agent_vision": agent.config.to_dict(), "frame_pool": 1}
    model_config = preset(config.preset, **overrides)
    examples = load_examples(config.data) if examples is None else examples
    examples = prepare(examples, model_config)
    train_index, val_index = split(len(examples), config.validation_fraction, config.seed)
    train_set, val_set = examples.subset(train_index), examples.subset(val_index)
    start_state = None
    if config.init_from is not None:
        start_model, _, _ = load(config.init_from)
        if start_model.config.to_dict() != model_config.to_dict() or isinstance(start_model, EvalEnsemble):
            raise ValueError(
                f"init_from {config.init_from}: its model config differs from preset {config.preset!r} "
                "with these overrides (or it is an ensemble); pass a single model's preset and overrides"
            )
        start_state = start_model.state_dict()
    members, history, start = [], [], time.perf_counter()
    for member in range(config.ensemble):
        seed = config.seed + member  # the split above is the same for every member
        torch.manual_seed(seed)
        model = EvalModel(model_config)
        if agent is not None:
            model.vision.resnet.load_state_dict(agent.resnet.state_dict())
        if start_state is not None:
            model.load_state_dict(start_state)
        # frozen: encode every frame once (for every member), not at every step
        if member == 0 and model_config.vision == "agent":
            train_set, val_set = (frozen_features(model, x) for x in (train_set, val_set))
        optimiser = torch.optim.Adam(model.parameters(), lr=config.lr)
        batches = BalancedBatches(train_set.label, config.batch_size, np.random.default_rng([seed, 2]))
        generator = torch.Generator().manual_seed(seed)
        model.train()
        for step in range(1, config.steps + 1):
            terms = losses(model, *_batch(train_set, next(batches)), generator=generator)
            optimiser.zero_grad()
            terms["total"].backward()
            optimiser.step()
            if step % 25 == 0 or step == config.steps:
                row = {k: round(float(v.detach()), 4) for k, v in terms.items() if k != "logit"}
                row |= {"step": step} | ({"member": member} if config.ensemble > 1 else {})
                history.append(row)
                if progress:
                    print(json.dumps(row), flush=True)
        members.append(model)
    member_accuracy, member_thresholds = [], []
    if config.ensemble == 1:
        model = members[0]
    else:
        model = EvalEnsemble(model_config, config.ensemble)
        for slot, trained in zip(model.members, members, strict=True):
            slot.load_state_dict(trained.state_dict())
            p = predict(trained, val_set)
            member_thresholds.append(_threshold(val_set.label, p))  # what it would have alone
            member_accuracy.append(balanced_accuracy(val_set.label, p >= member_thresholds[-1]))
    probability = predict(model, val_set)
    threshold = _threshold(val_set.label, probability)
    summary = {
        "episodes": len(examples),
        "train_episodes": len(train_set),
        "validation_episodes": len(val_set),
        "train_successes": int(train_set.label.sum()),
        "threshold": threshold,
        "validation_balanced_accuracy": balanced_accuracy(val_set.label, probability >= threshold),
        "validation_selection_score": selection_score(val_set.label, probability >= threshold, val_set.agent),
        "members": config.ensemble,
        "train_seconds": time.perf_counter() - start,
        "history": history,
        "train_config": asdict(config) | {"data": list(config.data)},
    }
    if config.ensemble > 1:
        summary["member_validation_balanced_accuracy"] = member_accuracy
        summary["member_thresholds"] = member_thresholds
    save(model, config.out, threshold, summary)
    return summary


def _threshold(label: np.ndarray, probability: np.ndarray) -> float:
    """Returns the best balanced-accuracy threshold, or 0.5 when the labels hold one class only."""
    return best_threshold(label, probability) if len(set(label)) == 2 else 0.5


@torch.no_grad()
def frozen_features(model: EvalModel, examples: Examples, batch_size: int = 16) -> Examples:
    """Returns the examples with their frames replaced by the model's frozen encoder features (float32)."""
    parts = [
        model.frozen_features(torch.from_numpy(examples.frames[i : i + batch_size])).numpy()
        for i in range(0, len(examples), batch_size)
    ]
    return Examples(**(vars(examples) | {"frames": np.concatenate(parts)}))


def prepare(examples: Examples, config: EvalModelConfig) -> Examples:
    """Returns examples shaped for a model: `num_frames` frames (subsampled evenly if more), pooled."""
    frames = examples.frames
    if frames.shape[1] != config.num_frames:
        if frames.shape[1] < config.num_frames:
            raise ValueError(
                f"examples have {frames.shape[1]} frames; the model needs {config.num_frames}: regenerate them"
            )
        keep = np.round(np.linspace(0, frames.shape[1] - 1, config.num_frames)).astype(int)
        frames = frames[:, keep]
        # The success frame moves with the subsampling: first kept frame on or after it.
        success = np.array(
            [
                config.num_frames if s >= examples.frames.shape[1] else int(np.searchsorted(keep, s))
                for s in examples.success_frame
            ],
            np.int32,
        )
        examples = Examples(**(vars(examples) | {"success_frame": success}))
    return Examples(**(vars(examples) | {"frames": pool_frames(frames, config.frame_pool)}))


def save(model: EvalModel | EvalEnsemble, directory: str | Path, threshold: float, summary: dict) -> None:
    """Writes a model directory: weights (safetensors) and its JSON description."""
    from safetensors.torch import save_file

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    state = {k: v.contiguous() for k, v in model.state_dict().items()}
    save_file(state, str(directory / MODEL_FILE))
    meta = {
        "format": META_FORMAT,
        "format_version": META_VERSION,
        "config": model.config.to_dict(),
        "members": len(model.members) if isinstance(model, EvalEnsemble) else 1,
        "threshold": threshold,
        "summary": summary,
    }
    tmp = directory / (META_FILE + ".tmp")
    tmp.write_text(json.dumps(meta, indent=1))
    tmp.replace(directory / META_FILE)


def load(directory: str | Path) -> tuple[EvalModel | EvalEnsemble, float, dict]:
    """Returns (model or ensemble in eval mode, threshold, description) of a model directory; ValueError if it
    is not one."""
    from safetensors.torch import load_file

    directory = Path(directory)
    meta_path = directory / META_FILE
    if not meta_path.exists():
        raise ValueError(
            f"{directory}: no {META_FILE}; pass a directory written by `playroom eval model train`"
        )
    meta = json.loads(meta_path.read_text())
    if meta.get("format") != META_FORMAT or meta.get("format_version") not in (1, META_VERSION):
        raise ValueError(
            f"{meta_path}: format {meta.get('format')!r} version {meta.get('format_version')!r}; "
            f"this build reads {META_FORMAT!r} versions 1 to {META_VERSION}"
        )
    config, members = EvalModelConfig.from_dict(meta["config"]), int(meta.get("members", 1))
    model = EvalModel(config) if members == 1 else EvalEnsemble(config, members)
    model.load_state_dict(load_file(str(directory / MODEL_FILE)))
    model.eval()
    return model, float(meta["threshold"]), meta


def score(directory: str | Path, examples: Examples) -> dict:
    """Returns the model's probabilities, decisions and accuracy on labelled examples, overall and per agent.

    For an ensemble, `members` also scores each member alone with the threshold it would have had alone
    (picked on the same validation split): the single-model baseline of the same run.
    """
    from training.evaluation.metrics import expected_calibration_error, r_squared, reliability_bins

    model, threshold, meta = load(directory)
    examples = prepare(examples, model.config)
    if model.config.vision == "agent":  # encode the frames once, for the ensemble and every member
        examples = frozen_features(model.members[0] if isinstance(model, EvalEnsemble) else model, examples)
    probability = predict(model, examples)
    decided = probability >= threshold
    per_agent = {}
    for agent in sorted(set(examples.agent.tolist())):
        mask = examples.agent == agent
        per_agent[agent] = {
            "episodes": int(mask.sum()),
            "measured_success": float(examples.label[mask].mean()),
            "predicted_success": float(decided[mask].mean()),
            "mean_probability": float(probability[mask].mean()),
            "balanced_accuracy": balanced_accuracy(examples.label[mask], decided[mask]),
        }
    bins = reliability_bins(examples.label, probability)
    measured = [a["measured_success"] for a in per_agent.values()]
    predicted = [a["predicted_success"] for a in per_agent.values()]
    r2 = r_squared(measured, predicted)
    members = []
    thresholds = meta.get("summary", {}).get("member_thresholds")
    if isinstance(model, EvalEnsemble) and thresholds:
        for k, (member, t) in enumerate(zip(model.members, thresholds, strict=True)):
            alone = predict(member, examples) >= t
            rates = [float(alone[examples.agent == a].mean()) for a in per_agent]
            members.append(
                {
                    "member": k,
                    "threshold": t,
                    "balanced_accuracy": balanced_accuracy(examples.label, alone),
                    "r2_across_agents": r_squared(measured, rates)["trend_line"],
                }
            )
    return {
        "episodes": len(examples),
        "successes": int(examples.label.sum()),
        "threshold": threshold,
        "balanced_accuracy": balanced_accuracy(examples.label, decided),
        "accuracy": float(np.mean(decided == examples.label)),
        "r2_across_agents": r2["trend_line"],
        "r2_identity_across_agents": r2["identity"],
        "selection_score": selection_score(examples.label, decided, examples.agent),
        "trend_slope": r2["slope"],
        "per_agent": per_agent,
        "reliability_bins": bins,
        "expected_calibration_error": expected_calibration_error(bins),
        "probability": probability.tolist(),
    } | ({"members": members} if members else {})
