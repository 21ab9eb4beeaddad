"""Paired comparison of two solvers' probe runs: per-episode outcomes in the JSON, McNemar, bootstrap."""

from __future__ import annotations

import json

import pytest

from playroom_cli.main import main
from training.probe_eval import ProbeResult, compare_probes, comparison_table, mcnemar_p, probe_json


def _run(solver: str, wins: dict[str, list[int]], seed: int = 1, wording: str = "fixed") -> dict:
    results = [
        ProbeResult(kind, i, bool(w), 100 + i, "checked", "instruction", "")
        for kind, row in wins.items()
        for i, w in enumerate(row)
    ]
    return probe_json(results, solver, seed, None, 8, wording=wording)


def test_mcnemar_exact_values():
    assert mcnemar_p(0, 0) == 1.0
    assert mcnemar_p(3, 3) == 1.0
    assert mcnemar_p(0, 6) == pytest.approx(2 / 64)  # all six discordant pairs one way
    assert mcnemar_p(6, 0) == mcnemar_p(0, 6)
    assert mcnemar_p(1, 5) == pytest.approx(2 * (1 + 6) / 64)


def test_probe_json_keeps_every_episode_and_the_rates():
    run = _run("x", {"go": [1, 0, 1, 1], "lift": [0, 0]})
    assert run["go"]["success"] == 0.75 and run["lift"]["episodes"] == 2
    assert [e["success"] for e in run["outcomes"]["go"]] == [True, False, True, True]
    assert run["outcomes"]["lift"][1] == {
        "index": 1,
        "success": False,
        "steps": 101,
        "reason": "checked",
        "answer": "",
        "stage": None,
        "saw_referent": None,
        "aim": None,
    }
    assert run["wording"] == "fixed" and "funnel" not in run["go"]  # no stages tracked: no funnel
    assert json.loads(json.dumps(run)) == run


AIM = {
    "near_steps": 40,
    "in_view_steps": 10,
    "closest_deg": 7.5,
    "yaw_deg": 1.0,
    "pitch_deg": -7.4,
    "range_m": 1.6,
}


def test_probe_json_counts_each_tasks_stages():
    results = [
        ProbeResult("lift", 0, False, 3800, "failure", "lift a duck", "", "never_saw", False),
        ProbeResult("lift", 1, False, 3800, "failure", "lift a duck", "", "not_aimed", True, AIM),
        ProbeResult("lift", 2, True, 300, "success", "lift a duck", "", "success", True),
        ProbeResult("count", 0, False, 300, "failure", "how many...", "red", "wrong_kind", None),
    ]
    run = probe_json(results, "x", 1, None, 8, wording="varied")
    assert run["lift"]["funnel"] == {
        "never_saw": 1,
        "not_approached": 0,
        "not_aimed": 1,
        "not_grabbed": 0,
        "grabbed_wrong": 0,
        "not_lifted": 0,
        "success": 1,
    }
    assert run["lift"]["saw_referent"] == {"saw": 2, "episodes": 3} and "saw_referent" not in run["count"]
    assert run["count"]["funnel"] == {"no_answer": 0, "wrong_kind": 1, "wrong_answer": 0, "success": 0}
    assert [e["stage"] for e in run["outcomes"]["lift"]] == ["never_saw", "not_aimed", "success"]
    assert run["outcomes"]["lift"][1]["aim"] == AIM and run["outcomes"]["lift"][0]["aim"] is None
    assert run["lift"]["aim"]["near"] == 1 and run["lift"]["aim"]["not_aimed_median"]["closest_deg"] == 7.5
    assert "aim" not in run["count"]
    assert run["wording"] == "varied"
    with pytest.raises(ValueError, match="--wording 'paper'"):
        probe_json(results, "x", 1, None, 8, wording="paper")


def test_pairs_episode_by_episode():
    a = _run("a", {"go": [0] * 10 + [1] * 10, "lift": [1, 0, 0, 0]})
    b = _run("b", {"go": [1] * 10 + [1] * 10, "lift": [0, 1, 0, 0]})
    result = compare_probes(a, b, resamples=2_000)
    go = result["tasks"]["go"]
    assert (go["only_a"], go["only_b"], go["difference"]) == (0, 10, 0.5)
    assert go["mcnemar_p"] == pytest.approx(2 / 1024, abs=1e-4)
    assert 0.2 < go["ci95_low"] <= 0.5 <= go["ci95_high"] <= 0.8
    lift = result["tasks"]["lift"]
    assert (lift["only_a"], lift["only_b"], lift["difference"], lift["mcnemar_p"]) == (1, 1, 0.0, 1.0)
    pooled = result["pooled"]
    assert pooled["episodes"] == 24 and (pooled["only_a"], pooled["only_b"]) == (1, 11)
    assert pooled["difference"] == pytest.approx(10 / 24, abs=1e-4)
    assert "**pooled**" in comparison_table(result)
    # The same solver against itself: no difference, nothing to test.
    same = compare_probes(a, a, resamples=500)["pooled"]
    assert (same["difference"], same["ci95_low"], same["ci95_high"], same["mcnemar_p"]) == (
        0.0,
        0.0,
        0.0,
        1.0,
    )


def test_the_bootstrap_is_seeded():
    a = _run("a", {"go": [0, 1, 0, 1, 1, 0], "count": [1, 0, 0]})
    b = _run("b", {"go": [1, 1, 0, 0, 1, 1], "count": [0, 1, 1]})
    assert compare_probes(a, b, seed=3) == compare_probes(a, b, seed=3)


def test_only_episodes_in_both_runs_are_paired():
    a = _run("a", {"go": [1, 0, 1, 0]})
    b = _run("b", {"go": [1, 1]})
    assert compare_probes(a, b)["tasks"]["go"]["episodes"] == 2


@pytest.mark.parametrize(
    "mangle, match",
    [
        (lambda r: r.pop("outcomes"), "outcomes"),
        (lambda r: r.update(seed=2), "'seed' differs"),
        (lambda r: r.update(held_out=["orange", "rubber duck"]), "'held_out' differs"),
        (lambda r: r.update(wording="varied"), "'wording' differs \\('fixed' vs 'varied'\\)"),
        (lambda r: r.pop("wording"), "'wording' differs \\('fixed' vs 'varied'\\)"),  # older: varied
        (lambda r: r.update(outcomes={"colour": r["outcomes"]["go"]}), "share no probe task"),
        (lambda r: r["outcomes"]["go"][0].pop("index"), r"outcomes\['go'\] must be a list"),
        (lambda r: r["outcomes"]["go"][1].update(success="yes"), r"outcomes\['go'\] must be a list"),
        (lambda r: r["outcomes"].update(go="11"), r"second result: outcomes\['go'\]"),
    ],
)
def test_runs_that_do_not_pair_are_refused_by_name(mangle, match):
    a = _run("a", {"go": [1, 0]})
    b = _run("b", {"go": [1, 1]})
    mangle(b)
    with pytest.raises(ValueError, match=match):
        compare_probes(a, b)


def test_results_from_before_wordings_pair_as_varied():
    a = _run("a", {"go": [1, 0]}, wording="varied")
    b = _run("b", {"go": [1, 1]})
    b.pop("wording")  # written before `--wording` existed, when every probe was paraphrased
    assert compare_probes(a, b)["tasks"]["go"]["only_b"] == 1


def test_results_of_several_seeds_pool_episode_by_episode():
    a1 = _run("a", {"go": [0, 0, 1, 1], "lift": [0, 1]}, seed=1)
    b1 = _run("b", {"go": [1, 1, 1, 0], "lift": [0, 1]}, seed=1)
    a2 = _run("a", {"go": [0, 0, 0, 1]}, seed=2)
    b2 = _run("b", {"go": [1, 1, 0, 1]}, seed=2)
    pooled = compare_probes([a1, a2], [b1, b2], resamples=500)
    go = pooled["tasks"]["go"]
    assert (go["episodes"], go["only_a"], go["only_b"]) == (8, 1, 4)
    assert go["difference"] == pytest.approx(3 / 8, abs=1e-4)
    assert pooled["pooled"]["episodes"] == 10 and pooled["seed"] == [1, 2]
    assert "seeds 1, 2" in comparison_table(pooled)
    # One seed alone is the one-pair comparison, whichever way it is given.
    assert compare_probes([a1], [b1], seed=4) == compare_probes(a1, b1, seed=4)
    # Pooled McNemar counts are the sums of the seeds' counts.
    one, two = (compare_probes(x, y)["pooled"] for x, y in ((a1, b1), (a2, b2)))
    assert pooled["pooled"]["only_b"] == one["only_b"] + two["only_b"]
    assert pooled["pooled"]["only_a"] == one["only_a"] + two["only_a"]


@pytest.mark.parametrize(
    "sides, match",
    [
        (([1, 2], [1]), r"2 baseline result\(s\) against 1"),
        (([], []), "need one or more pairs"),
        (([1, 1], [1, 1]), "pair 2: probe seed 1 .* given twice"),
        (([1, 1], [1, 1], "varied"), "pair 2: probe seed 1 .* given twice.*whatever the wording"),
        (([1, 2], [1, 3]), "pair 2: 'seed' differs"),
    ],
)
def test_pooled_results_that_do_not_pair_are_refused_by_name(sides, match):
    # A third entry is the second pair's wording (the same seed in another wording is no new episode).
    later = sides[2] if len(sides) > 2 else "fixed"
    side_a = [_run("a", {"go": [1, 0]}, s, "fixed" if i == 0 else later) for i, s in enumerate(sides[0])]
    side_b = [_run("b", {"go": [1, 1]}, s, "fixed" if i == 0 else later) for i, s in enumerate(sides[1])]
    with pytest.raises(ValueError, match=match):
        compare_probes(side_a, side_b)


def test_cli_compares_two_probe_runs(tmp_path, capsys):
    # A real probe run (the scripted solver reads no pixels: one colour episode is quick) against a
    # hand-made one with the episode lost.
    assert (
        main(["eval", "probes", "--solver", "scripted", "--tasks", "colour", "--episodes", "1"] + ["--json"])
        == 0
    )
    scripted = json.loads(capsys.readouterr().out)
    assert scripted["outcomes"]["colour"][0]["success"] is True
    lost = json.loads(json.dumps(scripted))
    lost["outcomes"]["colour"][0]["success"] = False
    (tmp_path / "a.json").write_text(json.dumps(scripted))
    (tmp_path / "b.json").write_text(json.dumps(lost))
    assert main(["eval", "compare", str(tmp_path / "a.json"), str(tmp_path / "b.json"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["pooled"]["difference"] == -1.0 and result["pooled"]["only_a"] == 1
    # --pair pools another seed's results (here hand-made) with the first pair.
    other = json.loads(json.dumps(scripted)) | {"seed": 2}
    (tmp_path / "a2.json").write_text(json.dumps(other))
    (tmp_path / "b2.json").write_text(json.dumps(other))
    argv = ["eval", "compare", str(tmp_path / "a.json"), str(tmp_path / "b.json"), "--json"]
    assert main(argv + ["--pair", str(tmp_path / "a2.json"), str(tmp_path / "b2.json")]) == 0
    pooled = json.loads(capsys.readouterr().out)
    assert pooled["seed"] == [0, 2] and pooled["pooled"]["episodes"] == 2
    assert pooled["pooled"]["difference"] == -0.5
    assert main(argv + ["--pair", str(tmp_path / "a.json"), str(tmp_path / "b.json")]) == 2
    assert "given twice" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{not json")
    assert main(["eval", "compare", str(tmp_path / "a.json"), str(tmp_path / "bad.json")]) == 2
    assert "bad.json: not a readable JSON file" in capsys.readouterr().err
