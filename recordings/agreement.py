"""Rater agreement as in the paper's table "Agreement between Human Annotations" (appendix "Human Annotations").

An item is one side of one episode: (session id, episode id, role). Its label is the majority of its
raters' labels, a tie counting as unsuccessful (section "Observational human evaluation": "in the case of
a tie ... the episode was considered unsuccessful"). Each rater counts once per item, with their latest
rating (a rater who re-rates corrects themself).

* `annotation_agreement`: the table's *accuracy* (the share of individual annotations equal to their
  item's majority label) and *balanced accuracy* (that share computed separately over items whose majority
  is success and failure, then averaged), over items with at least two raters.
* `per_rater_agreement`: each rater's agreement with the majority of the *other* raters of the same items
  (leave-one-out). Counting a rater inside the majority they are compared with inflates agreement, most
  with few raters: with two raters who disagree, the one who said "unsuccessful" always agrees with the
  tie-broken majority.
* `balanced_accuracy`: any predictor (an evaluation model, the task check) against majority labels.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from recordings.protocol import Rating

ItemKey = tuple[str, int, str]
"""(session_id, episode_id, role): one side of one episode."""
K = TypeVar("K")
Z_95 = 1.959964
"""Two-sided 95% normal quantile; the paper's "±" is a 95% CI of the mean."""

# Appendix table "rater_agreement", row "Human", in percent (accuracy, balanced accuracy). The table's
# columns read setter 87.56 / solver 91.88; the text of section "Observational human evaluation" gives the
# same two numbers the other way round (87.56 for solver episodes). We quote the table.
PAPER_HUMAN_AGREEMENT = {
    "setter": {
        "accuracy": 87.56,
        "accuracy_ci95": 0.22,
        "balanced_accuracy": 86.89,
        "balanced_accuracy_ci95": 0.24,
    },
    "solver": {
        "accuracy": 91.88,
        "accuracy_ci95": 0.05,
        "balanced_accuracy": 88.24,
        "balanced_accuracy_ci95": 0.10,
    },
}


def item_key(rating: Rating) -> ItemKey:
    """Returns the item a rating judges."""
    return (rating.session_id, rating.episode_id, rating.role)


def labels_by_item(ratings: Iterable[Rating]) -> dict[ItemKey, dict[str, bool]]:
    """Returns {item: {rater: label}}, each rater's latest rating of each item."""
    out: dict[ItemKey, dict[str, bool]] = {}
    for rating in sorted(ratings, key=lambda r: r.time_unix_s):
        out.setdefault(item_key(rating), {})[rating.rater] = rating.success
    return out


def majority(labels: Iterable[bool]) -> bool:
    """Returns the majority label; a tie (or no label) is unsuccessful."""
    labels = list(labels)
    return sum(labels) * 2 > len(labels)


def majority_labels(ratings: Iterable[Rating]) -> dict[ItemKey, bool]:
    """Returns each rated item's majority label (ties are unsuccessful)."""
    return {item: majority(by_rater.values()) for item, by_rater in labels_by_item(ratings).items()}


def ci95(p: float, n: int) -> float:
    """Returns the half-width of the normal-approximation 95% interval of a proportion p over n trials.

    Annotations of one episode are not independent, so this is a little narrow, as a CI of the mean is.
    """
    return Z_95 * math.sqrt(p * (1 - p) / n) if n else math.nan


@dataclass(frozen=True)
class Agreement:
    """How well individual annotations agree with majority labels (one row-and-role of the paper's table)."""

    items: int
    """Items counted (those with at least `min_raters` raters)."""
    annotations: int
    """Individual annotations of those items."""
    accuracy: float
    """Share of annotations equal to their item's majority label."""
    accuracy_ci95: float
    """Half-width of its 95% interval."""
    balanced_accuracy: float
    """Mean of that share over majority-success and majority-failure items (classes present only)."""
    balanced_accuracy_ci95: float
    """Half-width of its 95% interval."""

    def as_dict(self) -> dict[str, float | int]:
        """Returns the fields as a JSON-ready dict."""
        return dict(self.__dict__)


def annotation_agreement(ratings: Iterable[Rating], min_raters: int = 2) -> Agreement:
    """Returns the paper's accuracy and balanced accuracy of annotations against the majority label."""
    hits: dict[bool, list[bool]] = {True: [], False: []}
    items = 0
    for by_rater in labels_by_item(ratings).values():
        if len(by_rater) < min_raters:
            continue
        items += 1
        label = majority(by_rater.values())
        hits[label] += [value == label for value in by_rater.values()]
    return _agreement(items, hits)


def _agreement(items: int, hits: dict[bool, list[bool]]) -> Agreement:
    every = hits[True] + hits[False]
    accuracy = sum(every) / len(every) if every else math.nan
    per_class = [(sum(h) / len(h), len(h)) for h in hits.values() if h]
    balanced = sum(p for p, _ in per_class) / len(per_class) if per_class else math.nan
    # Var of a mean of k independent class accuracies: sum of their variances / k^2.
    balanced_ci = (
        Z_95 * math.sqrt(sum(p * (1 - p) / n for p, n in per_class)) / len(per_class)
        if per_class
        else math.nan
    )
    return Agreement(items, len(every), accuracy, ci95(accuracy, len(every)), balanced, balanced_ci)


@dataclass(frozen=True)
class RaterAgreement:
    """One rater against the majority of the other raters of the same items."""

    items: int
    """Items this rater rated that had at least one other rater."""
    agreed: int
    """Of those, items where the rater's label equals the others' majority (ties unsuccessful)."""

    @property
    def agreement(self) -> float:
        """agreed / items (NaN with no items)."""
        return self.agreed / self.items if self.items else math.nan


def per_rater_agreement(ratings: Iterable[Rating]) -> dict[str, RaterAgreement]:
    """Returns each rater's leave-one-out agreement with the majority of the other raters."""
    counts: dict[str, list[int]] = {}
    for by_rater in labels_by_item(ratings).values():
        for rater, label in by_rater.items():
            others = [v for r, v in by_rater.items() if r != rater]
            tally = counts.setdefault(rater, [0, 0])
            if others:
                tally[0] += 1
                tally[1] += label == majority(others)
    return {rater: RaterAgreement(n, agreed) for rater, (n, agreed) in sorted(counts.items())}


def balanced_accuracy(predicted: Mapping[K, bool], labels: Mapping[K, bool]) -> float:
    """Returns the mean of the true-positive and true-negative rates of `predicted` on the keys of `labels`.

    With one class absent from `labels` it is the other class's rate (as scikit-learn does); NaN with no
    labels. Raises KeyError naming the first labelled key `predicted` lacks.
    """
    hits: dict[bool, list[bool]] = {True: [], False: []}
    for key, label in labels.items():
        if key not in predicted:
            raise KeyError(f"predicted: no prediction for {key!r}")
        hits[bool(label)].append(bool(predicted[key]) == bool(label))
    rates = [sum(h) / len(h) for h in hits.values() if h]
    return sum(rates) / len(rates) if rates else math.nan


def player_name(role_info: Any) -> str:
    """Returns a row name for who played a role: "human", "scripted:NAME" or "policy:NAME@SHA8"."""
    if role_info.kind == "human":
        return "human"
    name = f"{role_info.kind}:{role_info.name}"
    if role_info.checkpoint_sha256:
        name += f"@{role_info.checkpoint_sha256[:8]}"
    return name


def agreement_report(root: str | Path, min_raters: int = 2) -> dict[str, Any]:
    """Returns the agreement table of every rated episode under `root` as JSON-ready data.

    Rows are (role rated, who played it), as in the paper's table; also each rater's leave-one-out
    agreement, and the task check's and the human setter's verdicts against the solver majority labels.
    """
    from recordings.reader import EpisodeReader, iter_sessions

    ratings: list[Rating] = []
    players: dict[ItemKey, str] = {}
    checks: dict[str, dict[ItemKey, bool]] = {"task_check": {}, "setter_verdict": {}}
    problems = []
    for session in iter_sessions(root):
        problems += [str(p) for p in session.problems]
        for directory in session.episode_dirs:
            try:
                episode = EpisodeReader(directory)  # headers only: chunks are not read
                rated = episode.ratings
            except ValueError as exc:
                problems.append(f"{directory}: {exc}")
                continue
            ratings += rated
            for role in {r.role for r in rated}:
                key = (episode.start.session_id, episode.start.episode_id, role)
                players[key] = player_name(episode.start.roles[role])
            solver_key = (episode.start.session_id, episode.start.episode_id, "solver")
            for name, value in (
                ("task_check", episode.end.task_success),
                ("setter_verdict", episode.end.verdict),
            ):
                if value is not None:
                    checks[name][solver_key] = value
    rows: dict[tuple[str, str], list[Rating]] = {}
    for rating in ratings:
        rows.setdefault((rating.role, players.get(item_key(rating), "?")), []).append(rating)
    labels = majority_labels(ratings)
    solver_labels = {k: v for k, v in labels.items() if k[2] == "solver"}
    predictors = {}
    for name, predicted in checks.items():
        covered = {k: v for k, v in solver_labels.items() if k in predicted}
        predictors[name] = {
            "episodes": len(covered),
            "balanced_accuracy": balanced_accuracy(predicted, covered),
        }
    return {
        "ratings": len(ratings),
        "items": len(labels),
        "rows": [
            {"role": role, "player": player, **annotation_agreement(group, min_raters).as_dict()}
            for (role, player), group in sorted(rows.items())
        ],
        "raters": {
            rater: {"items": a.items, "agreement": a.agreement}
            for rater, a in per_rater_agreement(ratings).items()
        },
        "vs_solver_majority": predictors,
        "paper_human": PAPER_HUMAN_AGREEMENT,
        "problems": problems,
    }
