"""Annotation episode types: each offline type plays and records its players; headers say the type."""

from __future__ import annotations

import pytest

from recordings import protocol
from recordings.reader import iter_sessions
from training.annotation import EPISODE_TYPES, episode_type, mark
from training.generate import GenerateConfig, generate
from training.setter_metrics import setter_metrics_of_dir


def _episodes(root):
    return [e for s in iter_sessions(root) for e in s]


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    root = tmp_path_factory.mktemp("demo")
    generate(GenerateConfig(out=str(root), episodes=1, seed=4, prompts=("lift",)), progress=False)
    return root


def test_human_demonstrations_are_marked(demo):
    (episode,) = _episodes(demo)
    assert episode_type(episode.start) == "human-demonstration"
    assert episode.start.seeds["episode_type"] == EPISODE_TYPES.index("human-demonstration")


def test_solver_offline_replays_the_recorded_setter_step_by_step(demo, tmp_path):
    (source,) = _episodes(demo)
    config = GenerateConfig(
        out=str(tmp_path), episodes=1, seed=1, episode_type="solver-offline", replay=str(demo), max_seconds=12
    )
    generate(config, progress=False)
    (episode,) = _episodes(tmp_path)
    assert episode_type(episode.start) == "solver-offline"
    setter = episode.start.roles["setter"]
    assert setter.name == f"replay:{source.start.session_id}/{source.start.episode_id}"
    assert (
        episode.start.roomspec_json == source.start.roomspec_json
        and episode.start.prompt == source.start.prompt
    )
    n = len(episode)
    assert n == 12 * 30  # the paper's offline episodes run the whole limit
    replayed, recorded = episode.table(), source.table()
    for column in ("setter.move", "setter.look", "setter.grab", "setter.say"):
        assert (
            replayed[column].to_pylist()[: min(n, len(source))]
            == recorded[column].to_pylist()[: min(n, len(source))]
        )


def test_setter_offline_has_an_idle_solver_and_judges_feasibility(tmp_path):
    config = GenerateConfig(
        out=str(tmp_path),
        episodes=1,
        seed=2,
        episode_type="setter-offline",
        prompts=("lift",),
        max_seconds=40,
        stop_at_verdict=True,
    )
    (result,) = generate(config, progress=False)
    (episode,) = _episodes(tmp_path)
    assert episode_type(episode.start) == "setter-offline"
    assert episode.start.roles["solver"].name == "idle"
    table = episode.table()
    assert set(table["solver.move"].to_pylist()) == {0} and not any(table["solver.say"].to_pylist())
    said = [s for s in table["setter.say"].to_pylist() if s]
    assert said and result["success"] is True  # the scripted setter asks only for things it has seen
    assert episode.end.task_success is True and episode.end.verdict is None
    metrics = setter_metrics_of_dir(tmp_path)  # what `playroom eval setter DIR` prints
    assert metrics["episodes_judged"] == 1 and metrics["task_success_rate"] == 1.0
    assert metrics["instruction_rate"] == 1.0 and metrics["prompt_kind_rate"] == 1.0  # a lift instruction
    assert metrics["mean_utterances_per_episode"] == 1.0


def test_joint_offline_records_both_agents(tmp_path):
    config = GenerateConfig(
        out=str(tmp_path),
        episodes=1,
        seed=3,
        episode_type="joint-offline",
        policy="random",
        setter_policy="scripted",
        prompts=("go",),
        max_seconds=6,
    )
    generate(config, progress=False)
    (episode,) = _episodes(tmp_path)
    assert episode_type(episode.start) == "joint-offline"
    assert episode.start.roles["solver"].name == "random"
    assert len(episode) == 6 * 30


def test_types_that_are_not_generated_are_refused_with_the_reason():
    with pytest.raises(ValueError, match="playroom serve --record"):
        GenerateConfig(out="x", episodes=1, episode_type="solver-online")
    with pytest.raises(ValueError, match="--replay"):
        GenerateConfig(out="x", episodes=1, episode_type="solver-offline")
    with pytest.raises(ValueError, match="allowed"):
        GenerateConfig(out="x", episodes=1, episode_type="joint")


def _start(setter: str, solver: str, seeds=None) -> protocol.EpisodeStart:
    roles = {"setter": protocol.RoleInfo(kind=setter), "solver": protocol.RoleInfo(kind=solver)}
    return protocol.EpisodeStart("s", 0, 0, "{}", "", "", roles, 1, 1, seeds=seeds or {})


def test_live_headers_get_their_type_from_who_played():
    assert episode_type(_start("human", "policy")) == "solver-online"
    assert episode_type(_start("human", "human")) == "human-demonstration"
    assert episode_type(_start("human", "scripted", mark({}, "solver-online"))) == "solver-online"
    with pytest.raises(ValueError, match="episode_type"):
        episode_type(_start("human", "human", {"episode_type": 99}))
