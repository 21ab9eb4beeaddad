"""Demonstration generation: recorded, readable, resumable, deterministic from the seed."""

from __future__ import annotations

import numpy as np
import pytest

from recordings.reader import SessionReader
from training.generate import GenerateConfig, finished_episodes, generate, session_of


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
