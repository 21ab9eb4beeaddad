"""Demonstration generation: recorded, readable, resumable, deterministic from the seed."""

from __future__ import annotations

import dataclasses
import json
import shutil

import numpy as np
import pytest

from playroom_cli.main import main
from recordings.reader import SessionReader
from training import generate as generate_module
from training.generate import (
    RUN_MANIFEST,
    GenerateConfig,
    RunMismatch,
    finished_episodes,
    generate,
    session_of,
)


def _tables(root):
    return {e.start.episode_id: e.table() for e in SessionReader(root / session_of(0))}


def test_generate_records_readable_episodes_and_resumes(tmp_path):
    config = GenerateConfig(out=str(tmp_path), episodes=2, seed=3, prompts=("go", "question about colour"))
    played = generate(config, progress=False)
    assert [r["episode_id"] for r in played] == [0, 1]
    episodes = list(SessionReader(tmp_path / session_of(0)))
    assert len(episodes) == 2
    for e in episodes:
        assert e.start.roles["setter"].kind == "scripted" and e.start.roles["solver"].kind == "scripted"
        assert e.start.seeds["run"] == 3 and e.start.room_seed >= 0
        assert len(e) == e.end.num_steps > 0  # one record per step played
        assert e.frames("solver").shape[1:] == (72, 96, 3)
        said = [s for s in e.table()["setter.say"].to_pylist() if s]
        assert said, "the setter gave an instruction"
    assert generate(config, progress=False) == []  # everything finished: nothing replayed
    assert finished_episodes(tmp_path / session_of(0)) == {0, 1}


def test_the_same_seed_gives_the_same_episodes(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for root in (a, b):
        generate(GenerateConfig(out=str(root), episodes=1, seed=5, prompts=("lift",)), progress=False)
    ta, tb = _tables(a)[0], _tables(b)[0]
    for column in ("step", "qpos", "solver.move", "solver.look", "setter.say", "solver.say"):
        assert ta.column(column).to_pylist() == tb.column(column).to_pylist(), column
    fa = SessionReader(a / session_of(0)).episode(0).frames("solver")
    fb = SessionReader(b / session_of(0)).episode(0).frames("solver")
    np.testing.assert_array_equal(fa, fb)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"episodes": 0}, "episodes"), ({"workers": 0}, "workers"), ({"prompts": ("dance",)}, "prompts")],
)
def test_bad_configs_name_the_field(tmp_path, kwargs, field):
    with pytest.raises(ValueError, match=field):
        GenerateConfig(out=str(tmp_path), **({"episodes": 1} | kwargs))


def test_every_prompt_may_be_generated(tmp_path):
    from sim.prompts import PROMPTS

    assert GenerateConfig(out=str(tmp_path), episodes=1, prompts=tuple(PROMPTS)).prompts == tuple(PROMPTS)


def test_resuming_with_another_seed_or_prompt_set_is_refused_by_name(tmp_path, capsys):
    def config(**kwargs):
        options = {
            "out": str(tmp_path),
            "episodes": 2,
            "seed": 3,
            "prompts": ("go", "lift"),
            "max_seconds": 10,
        }
        return GenerateConfig(**(options | kwargs))

    generate(config(episodes=1), progress=False)
    before = sorted(p.name for p in (tmp_path / session_of(0)).iterdir())
    refusals = {
        "seed": (config(seed=4), "--seed 4: .* --seed 3 "),
        "prompts": (config(prompts=("go",)), "--prompts go: .* --prompts go lift "),
        "no prompts": (config(prompts=None), r"--prompts \(none given\): .* --prompts go"),
    }
    for other, message in refusals.values():
        with pytest.raises(RunMismatch, match=message):
            generate(other, progress=False)
    assert sorted(p.name for p in (tmp_path / session_of(0)).iterdir()) == before  # nothing played
    # The command says so in one line and exits 2.
    argv = ["generate", "--out", str(tmp_path), "--episodes", "2", "--seed", "4", "--prompts", "go", "lift"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--seed 4" in err and "--seed 3" in err and RUN_MANIFEST in err
    # The same options in another order resume the run.
    assert [r["episode_id"] for r in generate(config(prompts=("lift", "go")), progress=False)] == [1]


def test_a_run_written_before_the_manifest_is_checked_against_its_episodes(tmp_path):
    generate(GenerateConfig(out=str(tmp_path), episodes=1, seed=3, prompts=("go",), max_seconds=10), False)
    (tmp_path / RUN_MANIFEST).unlink()
    with pytest.raises(RunMismatch, match="--seed 4: .* --seed 3 \\(its episodes' headers\\)"):
        generate(GenerateConfig(out=str(tmp_path), episodes=2, seed=4, prompts=("go",)), progress=False)
    assert not (tmp_path / RUN_MANIFEST).exists()
    assert generate(GenerateConfig(out=str(tmp_path), episodes=1, seed=3, prompts=("go",)), False) == []
    assert (tmp_path / RUN_MANIFEST).exists()


def test_recordings_check_accepts_a_run_of_several_sessions_and_finds_a_lost_episode(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.setattr(generate_module, "SESSION_EPISODES", 2)  # 3 episodes: 0-1 and 2, as 0-24 and 25-49
    generate(GenerateConfig(out=str(tmp_path), episodes=3, seed=1, prompts=("go",), max_seconds=10), False)
    assert [s.name for s in sorted(tmp_path.glob("session-*"))] == ["session-0000", "session-0001"]
    assert main(["recordings", "check", str(tmp_path)]) == 0, capsys.readouterr().err
    capsys.readouterr()
    # Episode 1 lost with its index entry (as after `recordings repair`): only the numbering tells.
    shutil.rmtree(tmp_path / "session-0000" / "episode-000001")
    assert main(["recordings", "repair", str(tmp_path / "session-0000")]) == 0
    capsys.readouterr()
    assert main(["recordings", "check", str(tmp_path)]) == 1
    assert "[1] are absent" in capsys.readouterr().err


def test_word_answers_play_the_same_episodes_with_only_the_answer_word(tmp_path):
    from sim.phrasing import parse_answer

    prompts = ("question about colour", "count", "question about existence")
    tables = {}
    for form in ("phrase", "word"):
        config = GenerateConfig(
            out=str(tmp_path / form), episodes=6, seed=5, prompts=prompts, answer_form=form
        )
        generate(config, progress=False)
        tables[form] = _tables(tmp_path / form)
    phrased = 0
    for i, word_table in tables["word"].items():
        phrase_table = tables["phrase"][i]
        for column in ("step", "qpos", "solver.move", "solver.look", "setter.say"):
            assert word_table.column(column).to_pylist() == phrase_table.column(column).to_pylist(), column
        pairs = [
            (p, w)
            for p, w in zip(
                phrase_table["solver.say"].to_pylist(), word_table["solver.say"].to_pylist(), strict=True
            )
            if p or w
        ]
        assert pairs, f"episode {i}: the solver answered"
        for p, w in pairs:
            assert len(w.split()) == 1 or w.startswith("i "), (p, w)  # one word ("i can't see one" stays)
            kind = next(k for k in ("colour", "existence", "count") if parse_answer(k, p) is not None)
            assert parse_answer(kind, w) == parse_answer(kind, p), (p, w)
            phrased += p != w
    assert phrased, "some phrase answers had more words than the answer"
    # A run of one form does not resume as the other; a manifest from before the option means phrase.
    with pytest.raises(RunMismatch, match="--answers word: .* --answers phrase"):
        generate(GenerateConfig(out=str(tmp_path / "phrase"), episodes=6, seed=5, prompts=prompts,
                                answer_form="word"), progress=False)  # fmt: skip
    manifest = tmp_path / "phrase" / RUN_MANIFEST
    recorded = json.loads(manifest.read_text())
    del recorded["answers"]
    manifest.write_text(json.dumps(recorded))
    before = GenerateConfig(out=str(tmp_path / "phrase"), episodes=6, seed=5, prompts=prompts)
    with pytest.raises(RunMismatch, match="--answers word: .* --answers phrase"):
        generate(before, progress=False)  # word is the default now; the set was phrase
    assert generate(dataclasses.replace(before, answer_form="phrase"), progress=False) == []
    with pytest.raises(ValueError, match="--answers 'short'; allowed: phrase, word"):
        GenerateConfig(out=str(tmp_path), episodes=1, answer_form="short")


def test_fetch_by_watching_is_recorded_and_a_run_resumes_only_as_it_was_played(tmp_path):
    prompts = ("lift", "position object")
    played = {}
    for fetch in ("walk-then-aim", "watch"):
        config = GenerateConfig(out=str(tmp_path / fetch), episodes=2, seed=7, prompts=prompts, fetch=fetch)
        played[fetch] = generate(config, progress=False)
        assert json.loads((tmp_path / fetch / RUN_MANIFEST).read_text())["fetch"] == fetch
    assert all(r["success"] for r in played["watch"]), played["watch"]
    # The same rooms and instructions, played another way (watching grabs sooner).
    assert [r["prompt"] for r in played["watch"]] == [r["prompt"] for r in played["walk-then-aim"]]
    assert (
        _tables(tmp_path / "watch")[0]["solver.look"].to_pylist()
        != _tables(tmp_path / "walk-then-aim")[0]["solver.look"].to_pylist()
    )
    with pytest.raises(RunMismatch, match="--fetch watch: .* --fetch walk-then-aim"):
        generate(GenerateConfig(out=str(tmp_path / "walk-then-aim"), episodes=2, seed=7, prompts=prompts,
                                fetch="watch"), progress=False)  # fmt: skip
    manifest = tmp_path / "walk-then-aim" / RUN_MANIFEST
    recorded = json.loads(manifest.read_text())
    del recorded["fetch"]  # a set from before the option fetched walking, then aiming
    manifest.write_text(json.dumps(recorded))
    before = GenerateConfig(out=str(tmp_path / "walk-then-aim"), episodes=2, seed=7, prompts=prompts)
    assert generate(before, progress=False) == []
    with pytest.raises(ValueError, match="--fetch 'run'; allowed: walk-then-aim, watch"):
        GenerateConfig(out=str(tmp_path), episodes=1, fetch="run")
