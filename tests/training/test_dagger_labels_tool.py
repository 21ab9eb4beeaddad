"""tools/dagger_labels.py: what the DAgger expert labels on the agent's own states."""

from __future__ import annotations

import numpy as np
from tools_testlib import load_tool

from training.agent.inputs import PAD_ID


def _unroll(moves, grabs, words):
    return {
        "expert_move": np.asarray(moves, np.int64),
        "expert_grab": np.asarray(grabs, np.bool_),
        "expert_word": np.asarray(words, np.int64),
    }


def test_labels_are_counted_over_unrolls_no_ops_and_pads_left_out():
    tool = load_tool("dagger_labels")
    unrolls = [
        _unroll([0, 3, 0], [False, False, True], [PAD_ID, PAD_ID, PAD_ID]),
        _unroll([1, 1, 0], [False, False, False], [PAD_ID, 7, PAD_ID]),
    ]
    assert tool.label_counts(unrolls) == {"steps": 6, "move": 3, "grab": 1, "word": 1}
    assert tool.label_counts([]) == {"steps": 0, "move": 0, "grab": 0, "word": 0}


def test_a_trace_names_the_nested_skills_and_folds_them_into_runs():
    tool = load_tool("dagger_labels")

    def navigate():
        yield 1
        yield 2

    def fetch():
        yield from navigate()

    def lift():
        yield from fetch()

    plan = lift()
    next(plan)
    assert tool.skill_of(plan) == "fetch/navigate"  # below the plan's own top
    assert tool.skill_of(None) == "-"
    alone = navigate()
    next(alone)
    assert tool.skill_of(alone) == "navigate"  # nothing below the top: the top itself, not "no plan"
    assert tool.runs(["-", "-", "a", "a", "a", "-"]) == [["-", 2], ["a", 3], ["-", 1]]
    assert tool.runs([]) == []
