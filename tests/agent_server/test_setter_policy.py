"""Who sets when a person plays the solver: `ServerConfig.setter_policy` resolves "auto" from the solver
policy, a trained setter gets a prompt drawn among the ones it was trained on, and the bundled names are
per role."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from agent_server.config import ServerConfig
from agent_server.players import make_player, player_info
from sim import SimConfig, language
from sim.players import RandomPlayer
from sim.prompts import PROMPTS, cue, cue_from_text
from sim.scripted import ScriptedSetter
from training.agent.configuration import TINY
from training.agent.modeling import Agent
from training.agent.policy import Policy
from training.policies import has_default, policy_dir, trained_prompts


@pytest.fixture
def checkpoint(tmp_path):
    torch.manual_seed(0)
    Policy(Agent(TINY), seed=0).save(tmp_path / "ckpt")
    return tmp_path / "ckpt"


def test_auto_setter_follows_the_solver_policy(checkpoint):
    assert ServerConfig(policy="scripted").setter_policy == "scripted"
    assert ServerConfig(policy="random").setter_policy == "random"
    assert ServerConfig(policy="idle").setter_policy == "idle"
    assert ServerConfig(policy=str(checkpoint)).setter_policy == "scripted"
    assert ServerConfig(policy="default").setter_policy == (
        "default" if has_default("setter") else "scripted"
    )
    assert ServerConfig(policy="scripted", setter_policy=str(checkpoint)).setter_policy == str(checkpoint)


def test_an_unknown_setter_policy_names_what_is_allowed():
    with pytest.raises(ValueError, match="ServerConfig.setter_policy: 'nope'; allowed: auto, scripted"):
        ServerConfig(setter_policy="nope")


def test_a_trained_setter_gets_a_prompt_it_was_trained_on(checkpoint):
    assert trained_prompts(str(checkpoint)) is None  # no provenance: every judgeable prompt may be drawn
    (checkpoint / "provenance.json").write_text(json.dumps({"prompts": ["count"]}), encoding="utf-8")
    assert trained_prompts(str(checkpoint)) == ("count",)
    for seed in range(5):
        setter = make_player(str(checkpoint), "setter", np.random.default_rng(seed), SimConfig())
        assert isinstance(setter, Policy)
        assert setter.prompt_text.startswith(PROMPTS["count"])
        assert setter.prompt.any(), "the setter policy was not given its prompt"
        assert player_info(setter, str(checkpoint)).kind == "policy"


def test_a_given_prompt_is_what_the_setter_plays(checkpoint):
    text = cue("count", "refer to objects by colour").text
    trained = make_player(str(checkpoint), "setter", np.random.default_rng(0), SimConfig(), prompt=text)
    assert trained.prompt_text == text
    assert (trained.prompt == language.encode(text, trained.config.text_tokens)).all()
    scripted = make_player("scripted", "setter", np.random.default_rng(0), SimConfig(), prompt=text)
    assert scripted.prompt_text == text
    # Free text no agent setter can play is refused by name, never swapped for a prompt of its own.
    with pytest.raises(ValueError, match=r"NewEpisode.prompt: 'dance!' is not a prompt an agent setter"):
        make_player("scripted", "setter", np.random.default_rng(0), SimConfig(), prompt="dance!")
    assert cue_from_text("count") is not None


def test_setter_prompts_restrict_what_an_agent_setter_draws(checkpoint):
    chosen = ("go", "count")
    texts = {PROMPTS[p] for p in chosen}
    for seed in range(12):
        scripted = make_player("scripted", "setter", np.random.default_rng(seed), SimConfig(), prompts=chosen)
        assert any(scripted.prompt_text.startswith(t) for t in texts), scripted.prompt_text
    # A trained setter draws among the prompts it was trained on that are also allowed.
    (checkpoint / "provenance.json").write_text(json.dumps({"prompts": ["count", "lift"]}), encoding="utf-8")
    for seed in range(5):
        trained = make_player(
            str(checkpoint), "setter", np.random.default_rng(seed), SimConfig(), prompts=chosen
        )
        assert trained.prompt_text.startswith(PROMPTS["count"])
    assert ServerConfig(setter_prompts=chosen).setter_prompts == chosen
    with pytest.raises(ValueError, match=r"ServerConfig.setter_prompts: \['freestyle activity', 'dance'\]"):
        ServerConfig(setter_prompts=("go", "freestyle activity", "dance"))


def test_live_trained_players_hold_repeated_utterances_unless_asked(checkpoint):
    assert ServerConfig().repeat_utterances is False
    for role in ("solver", "setter"):
        held = make_player(str(checkpoint), role, np.random.default_rng(0), SimConfig(), say_repeats=False)
        free = make_player(str(checkpoint), role, np.random.default_rng(0), SimConfig())
        assert held.say_repeats is False and free.say_repeats is True


def test_a_live_solver_trained_at_15_hz_holds_each_action_two_steps(checkpoint):
    from training.rl.action_repeat import RepeatingPlayer, write_action_repeat

    assert not isinstance(
        make_player(str(checkpoint), "solver", np.random.default_rng(0), SimConfig()), RepeatingPlayer
    )
    write_action_repeat(checkpoint, 2)
    solver = make_player(str(checkpoint), "solver", np.random.default_rng(0), SimConfig(), say_repeats=False)
    assert isinstance(solver, RepeatingPlayer) and solver.repeat == 2 and solver.say_repeats is False
    assert solver.last_internals == {}  # before its first step; the viewers read it through the wrapper


def test_scripted_and_random_setters_still_play(checkpoint):
    setter = make_player("scripted", "setter", np.random.default_rng(0), SimConfig())
    assert isinstance(setter, ScriptedSetter) and setter.prompt_text
    assert isinstance(make_player("random", "setter", np.random.default_rng(0), SimConfig()), RandomPlayer)


def test_default_is_the_bundled_policy_of_each_role():
    assert policy_dir("default", "solver").name == "default"
    if has_default("setter"):
        assert policy_dir("default", "setter").name == "default_setter"
    else:
        with pytest.raises(ValueError, match="the bundled setter policy"):
            policy_dir("default", "setter")
    with pytest.raises(ValueError, match="role: 'judge'; allowed: solver, setter"):
        policy_dir("default", "judge")


def test_a_live_server_lets_a_trained_setter_set_for_a_human_solver(checkpoint, tmp_path):
    from live_testlib import running_server, server_log

    from playclient import Session
    from recordings.reader import SessionReader

    (checkpoint / "provenance.json").write_text(json.dumps({"prompts": ["lift"]}), encoding="utf-8")
    record_dir = tmp_path / "live"
    with running_server(record_dir, "--setter-policy", str(checkpoint)) as (process, endpoint):
        with Session.connect(endpoint, seed=3, timeout=60.0) as session:
            reply = session.new_episode(seed=5, human_role="solver")
            step = session.wait_for(
                lambda s: s.episode_id == reply.episode_id and s.step >= 5 and s.human_roles == ("solver",),
                timeout=30,
            )
            assert step.prompt.startswith(PROMPTS["lift"]), step.prompt
            session.end(verdict=False)
            session_id = session.session_id
    assert process.returncode == 0, server_log(record_dir)
    episode = next(
        e for e in SessionReader(record_dir / session_id) if e.start.episode_id == reply.episode_id
    )
    setter = episode.start.roles["setter"]
    assert setter.kind == "policy" and setter.checkpoint_sha256, setter
    assert episode.start.roles["solver"].kind == "human"
    assert episode.start.prompt.startswith(PROMPTS["lift"])
