"""Scores of an evaluation model: balanced accuracy, its threshold, calibration bins, R² across agents."""

from __future__ import annotations

import numpy as np


def balanced_accuracy(label: np.ndarray, predicted: np.ndarray) -> float:
    """Returns the mean of the success and failure recalls (paper section "Evaluation Models").

    With only one class present it is that class's recall (the other is undefined, not 0).
    """
    label, predicted = np.asarray(label, bool), np.asarray(predicted, bool)
    recalls = [float(np.mean(predicted[label == c] == c)) for c in (True, False) if np.any(label == c)]
    return float(np.mean(recalls)) if recalls else float("nan")


def best_threshold(label: np.ndarray, probability: np.ndarray) -> float:
    """Returns the probability threshold with the highest balanced accuracy on (validation) data.

    The paper labels each episode "using a threshold determined on a human validation dataset".
    """
    label, probability = np.asarray(label, bool), np.asarray(probability, float)
    candidates = np.unique(np.concatenate([[0.5], probability]))
    scores = np.array([balanced_accuracy(label, probability >= t) for t in candidates])
    tied = candidates[scores == scores.max()]
    return float((tied.min() + tied.max()) / 2)  # the middle of the best range, not its edge


def reliability_bins(label: np.ndarray, probability: np.ndarray, bins: int = 10) -> list[dict]:
    """Returns calibration bins: for each probability range, its count, mean prediction and success rate."""
    label, probability = np.asarray(label, float), np.asarray(probability, float)
    edges = np.linspace(0.0, 1.0, bins + 1)
    index = np.clip(np.digitize(probability, edges[1:-1]), 0, bins - 1)
    out = []
    for b in range(bins):
        mask = index == b
        out.append(
            {
                "low": float(edges[b]),
                "high": float(edges[b + 1]),
                "count": int(mask.sum()),
                "mean_predicted": float(probability[mask].mean()) if mask.any() else None,
                "observed": float(label[mask].mean()) if mask.any() else None,
            }
        )
    return out


def expected_calibration_error(bins: list[dict]) -> float:
    """Returns the count-weighted mean |observed - predicted| over reliability bins."""
    total = sum(b["count"] for b in bins)
    if not total:
        return float("nan")
    return float(
        sum(b["count"] * abs(b["observed"] - b["mean_predicted"]) for b in bins if b["count"]) / total
    )


def r_squared(actual: np.ndarray, predicted: np.ndarray) -> dict[str, float]:
    """Returns R² of predicted against actual success rates across agents.

    "trend_line": the squared Pearson correlation, i.e. R² of the least-squares line (the paper's figure
    reports the trend line and its R², 0.923); "identity": 1 - SS_res / SS_tot about the line y = x.
    """
    actual, predicted = np.asarray(actual, float), np.asarray(predicted, float)
    if len(actual) < 2 or np.ptp(actual) == 0:
        return {"trend_line": float("nan"), "identity": float("nan"), "slope": float("nan")}
    r = np.corrcoef(actual, predicted)[0, 1] if np.ptp(predicted) > 0 else 0.0
    ss_res = float(np.sum((predicted - actual) ** 2))
    ss_tot = float(np.sum((actual - actual.mean()) ** 2))
    slope = float(np.polyfit(actual, predicted, 1)[0])
    return {"trend_line": float(r * r), "identity": 1.0 - ss_res / ss_tot, "slope": slope}


SELECTION_WEIGHTS = {"human_analogue": 0.5, "weak_agent": 0.25, "strong_agent": 0.25}
"""The paper's model-selection score weighs validation balanced accuracy 0.5 on human episodes, 0.25 on a weak
agent's and 0.25 on a strong agent's (appendix "Evaluation models"). Ours has no human episodes; the nearest
honest analogue (our definition, not the paper's) puts in the human share the scripted solvers that stand in
for human players, of every quality (`scripted`, `noisy-*`, `wrong-object`), in the weak share the
near-random ones (`random`, `idle`), and in the strong share trained agents' rollouts (`default` or a
checkpoint)."""
WEAK_AGENTS = ("random", "idle")


def selection_group(agent: str) -> str:
    """Returns the `SELECTION_WEIGHTS` group of a solver name."""
    from training.evaluation.agents import SOLVER_AGENTS

    if agent in WEAK_AGENTS:
        return "weak_agent"
    if agent in SOLVER_AGENTS:
        return "human_analogue"
    return "strong_agent"


def selection_score(label: np.ndarray, decided: np.ndarray, agents: np.ndarray) -> dict:
    """Returns the model-selection score (`SELECTION_WEIGHTS`): the weighted balanced accuracies of the
    groups, with each group's own, over the groups present (weights renormalised; `missing` names the others)."""
    label, decided, agents = np.asarray(label, bool), np.asarray(decided, bool), np.asarray(agents, str)
    groups = np.array([selection_group(a) for a in agents.tolist()], dtype=str)
    present = {}
    for name in SELECTION_WEIGHTS:
        mask = groups == name
        if mask.any():
            present[name] = {
                "balanced_accuracy": balanced_accuracy(label[mask], decided[mask]),
                "episodes": int(mask.sum()),
            }
    total = sum(SELECTION_WEIGHTS[g] for g in present)
    score = (
        sum(SELECTION_WEIGHTS[g] * v["balanced_accuracy"] for g, v in present.items()) / total
        if total
        else float("nan")
    )
    return {"score": score, "groups": present, "missing": [g for g in SELECTION_WEIGHTS if g not in present]}
