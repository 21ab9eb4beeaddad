"""Evaluation-model examples: played episodes of both classes, and recorded episodes labelled by ratings."""

from __future__ import annotations

import numpy as np
import pytest

from recordings import protocol
from recordings.ratings import add_ratings
from recordings.reader import iter_sessions
from training.evaluation.agents import make_agent
from training.evaluation.data import (
    ALL_GAMES,
    GenerateExamplesConfig,
    examples_from_recordings,
    play_example,
    recorded_label,
)
from training.generate import GenerateConfig, generate


def test_played_examples_have_the_appendix_inputs_and_both_classes():
    config = GenerateExamplesConfig(
        out="unused", episodes=7, seed=1, agents=("scripted", "idle"), game_fraction=0.0
    )
    labels = []
    for i in (0, 1):  # agents in turn: scripted, then idle
        example, agent, source = play_example(config, i)
        assert source.startswith("probe:")
        assert example["frames"].shape == (32, 72, 96, 3) and example["frames"].dtype == np.uint8
        assert example["instruction"].shape == (16,) and example["instruction"][0] > 1  # a real word
        assert example["answer"].shape == (10,)
        labels.append((agent, example["label"], example["success_frame"]))
    assert labels[0][:2] == ("scripted", True) and labels[0][2] < 32
    assert labels[1] == ("idle", False, 32)


def test_the_same_seed_gives_the_same_example():
    config = GenerateExamplesConfig(out="unused", episodes=3, seed=5, agents=("random",), game_fraction=0.0)
    a, _, _ = play_example(config, 2)
    b, _, _ = play_example(config, 2)
    assert np.array_equal(a["frames"], b["frames"]) and a["label"] == b["label"]


@pytest.mark.parametrize("game", ["push object", "describe location", "do two things in a row"])
def test_the_games_judged_since_issue_26_play_as_themselves_and_are_labelled_by_their_checks(game):
    config = GenerateExamplesConfig(
        out="unused", episodes=1, seed=3, agents=("scripted",), game_fraction=1.0, games=(game,), num_frames=4
    )
    example, agent, source = play_example(config, 0)
    assert source == f"game:{game}" and agent == "scripted"
    assert example["label"] and example["success_frame"] < 4  # the expert does it, and its check says so


def test_all_games_draws_every_judgeable_prompt_and_unjudgeable_games_are_refused():
    from collections import Counter

    config = GenerateExamplesConfig(out="unused", episodes=1, games=ALL_GAMES)
    from sim.prompts import judgeable_prompts, sample_prompt

    rng = np.random.default_rng(0)
    drawn = Counter(sample_prompt(rng, judgeable_only=True).prompt for _ in range(4000))
    assert set(drawn) == set(judgeable_prompts()) and len(drawn) == 17 and config.games == "all"
    with pytest.raises(ValueError, match=r"games: \[.freestyle activity.\] not judgeable"):
        GenerateExamplesConfig(out="unused", episodes=1, games=("freestyle activity",))
    with pytest.raises(ValueError, match=r"games: \['juggle'\]"):
        GenerateExamplesConfig(out="unused", episodes=1, games=("juggle",))


def test_wrong_object_solver_is_refused_for_unknown_names():
    with pytest.raises(ValueError, match="allowed"):
        make_agent("expert", np.random.default_rng(0))
    with pytest.raises(ValueError, match="checkpoint directory"):
        GenerateExamplesConfig(out="unused", episodes=1, agents=("expert",))


def test_a_trained_policy_plays_agent_rollout_examples(tmp_path):
    import torch

    from training.agent.configuration import make_config
    from training.agent.modeling import Agent
    from training.agent.policy import save_agent

    torch.manual_seed(0)
    save_agent(Agent(make_config("tiny")), tmp_path / "agent")
    config = GenerateExamplesConfig(
        out="unused", episodes=1, seed=3, agents=(str(tmp_path / "agent"),), game_fraction=0.0,
        max_seconds_after_instruction=1.0,
    )  # fmt: skip
    example, agent, _ = play_example(config, 0)
    assert agent == str(tmp_path / "agent")
    assert example["frames"].shape == (32, 72, 96, 3) and example["instruction"][0] > 1
    again, _, _ = play_example(config, 0)
    assert np.array_equal(example["frames"], again["frames"])  # the policy's sampling is seeded per episode


def test_recorded_episodes_take_the_majority_of_their_solver_ratings(tmp_path):
    generate(GenerateConfig(out=str(tmp_path), episodes=1, seed=2, prompts=("go",)), progress=False)
    (episode,) = [e for s in iter_sessions(tmp_path) for e in s]
    label, step = recorded_label(episode)
    assert label is episode.end.verdict and (step is not None) == bool(label)
    sid, eid = episode.start.session_id, episode.start.episode_id
    add_ratings(
        episode.path,
        [
            protocol.Rating(eid, "a", False, None, 1.0, "solver", sid),
            protocol.Rating(eid, "b", True, 40, 2.0, "solver", sid),
            protocol.Rating(eid, "c", True, 9, 3.0, "setter", sid),  # a setter rating does not count
        ],
    )
    assert recorded_label(episode) == (False, None)  # 1 to 1 is a tie: unsuccessful
    examples = examples_from_recordings(tmp_path)
    assert len(examples) == 1 and not examples.label[0] and examples.frames.shape[1:] == (32, 72, 96, 3)
    assert examples.source[0] == f"recording:{sid}/{eid}"
