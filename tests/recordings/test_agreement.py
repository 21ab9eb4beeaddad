"""Majority labels, annotation agreement and balanced accuracy, against values computed by hand."""

import json
import math

import pytest
from rating_testlib import write_session

from playroom_cli.main import main
from recordings.agreement import (
    Z_95,
    annotation_agreement,
    balanced_accuracy,
    majority,
    majority_labels,
    per_rater_agreement,
)
from recordings.protocol import Rating
from recordings.rating_import import SessionIndex


def _r(episode, rater, success, role="solver", t=1.0):
    return Rating(episode, rater, success, 0 if success else None, t, role, "s")


# Item A: T T F -> T.  B: F T -> tie -> F.  C: T T T F -> T.  D: T (one rater).  E (setter): F F -> F.
RATINGS = [
    _r(0, "a", True), _r(0, "b", True), _r(0, "c", False),
    _r(1, "a", False), _r(1, "b", True),
    _r(2, "a", True), _r(2, "b", True), _r(2, "c", True), _r(2, "d", False),
    _r(3, "a", True),
    _r(0, "a", False, "setter"), _r(0, "c", False, "setter"),
]  # fmt: skip


def test_majority_breaks_ties_as_unsuccessful():
    assert majority([True, True, False]) and not majority([True, False]) and not majority([])
    labels = majority_labels(RATINGS)
    assert labels == {
        ("s", 0, "solver"): True,
        ("s", 1, "solver"): False,
        ("s", 2, "solver"): True,
        ("s", 3, "solver"): True,
        ("s", 0, "setter"): False,
    }


def test_a_raters_latest_rating_replaces_their_earlier_one():
    changed = RATINGS + [_r(1, "a", True, t=2.0)]  # a now says success on B: T T -> T
    assert majority_labels(changed)[("s", 1, "solver")] is True
    assert annotation_agreement(changed).annotations == 11  # still one annotation per rater and item


def test_annotation_agreement_matches_the_hand_count():
    result = annotation_agreement(RATINGS)
    # Items with >= 2 raters: A, B, C, E; 11 annotations, 8 equal to their majority (2 + 1 + 3 + 2).
    assert (result.items, result.annotations) == (4, 11)
    assert result.accuracy == pytest.approx(8 / 11)
    assert result.accuracy_ci95 == pytest.approx(Z_95 * math.sqrt(8 / 11 * 3 / 11 / 11))
    # Majority-success items A, C: 5 of 7 agree; majority-failure items B, E: 3 of 4.
    assert result.balanced_accuracy == pytest.approx((5 / 7 + 3 / 4) / 2)
    var = (5 / 7) * (2 / 7) / 7 + (3 / 4) * (1 / 4) / 4
    assert result.balanced_accuracy_ci95 == pytest.approx(Z_95 * math.sqrt(var) / 2)
    assert annotation_agreement(RATINGS, min_raters=3).annotations == 7  # A and C only


def test_per_rater_agreement_leaves_the_rater_out():
    got = {rater: (a.items, a.agreed) for rater, a in per_rater_agreement(RATINGS).items()}
    # a: A (others b T, c F: tie -> F) no; B (b T) no; C (T T F -> T) yes; D no others; E (c F) yes.
    assert got == {"a": (4, 2), "b": (3, 1), "c": (3, 2), "d": (1, 0)}
    assert per_rater_agreement(RATINGS)["a"].agreement == 0.5


def test_balanced_accuracy_of_a_predictor():
    labels = {1: True, 2: True, 3: False, 4: False, 5: False}
    predicted = {1: True, 2: False, 3: False, 4: True, 5: False, 6: True}
    assert balanced_accuracy(predicted, labels) == pytest.approx((1 / 2 + 2 / 3) / 2)
    assert balanced_accuracy({1: False, 2: True}, {1: False, 2: False}) == 0.5  # one class: its rate
    assert math.isnan(balanced_accuracy({}, {}))
    with pytest.raises(KeyError, match="predicted: no prediction for 9"):
        balanced_accuracy(predicted, {9: True})


def test_rate_agreement_cli_reports_rows_raters_and_the_task_check(tmp_path, capsys):
    session = write_session(tmp_path / "s0", "s0", (8, 8))
    ratings = [
        Rating(0, "a", True, 3, 1.7e9, "solver", "s0"),
        Rating(0, "b", False, None, 1.7e9, "solver", "s0"),
        Rating(1, "a", False, None, 1.7e9, "solver", "s0"),
        Rating(1, "b", False, None, 1.7e9, "solver", "s0"),
        Rating(1, "a", True, 2, 1.7e9, "setter", "s0"),
    ]
    SessionIndex(session).store(ratings)
    assert main(["rate", "agreement", str(tmp_path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ratings"] == 5 and report["items"] == 3
    solver_row, setter_row = sorted(report["rows"], key=lambda row: row["role"] != "solver")
    assert solver_row["player"] == "policy:synthetic-solver@00000000"
    # Episode 0: T F -> tie -> F (1 of 2 agree); episode 1: F F -> F (2 of 2): 3 of 4, no success class.
    assert (solver_row["items"], solver_row["annotations"], solver_row["accuracy"]) == (2, 4, 0.75)
    assert solver_row["balanced_accuracy"] == 0.75
    assert setter_row["player"] == "scripted:synthetic-setter" and setter_row["items"] == 0
    assert setter_row["accuracy"] is None  # one rater: nothing to agree with (NaN printed as null)
    assert report["raters"] == {"a": {"items": 2, "agreement": 0.5}, "b": {"items": 2, "agreement": 0.5}}
    # Synthetic episodes all end with task_success True; both majorities are failures.
    assert report["vs_solver_majority"]["task_check"] == {"episodes": 2, "balanced_accuracy": 0.0}
    assert report["paper_human"]["solver"]["accuracy"] == 91.88
