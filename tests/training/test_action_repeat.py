"""A 15 Hz agent: checkpoints record their action repeat, a repeating player holds its actions (move and
look, not grab or speech) and passes on what it heard meanwhile, and probes play such a checkpoint so."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import pytest
import torch

from sim.actions import AvatarAction
from training.agent.configuration import TINY
from training.agent.modeling import Agent
from training.agent.policy import Policy, save_agent
from training.rl.action_repeat import (
    ACTING,
    RepeatingPlayer,
    act_players,
    at_trained_rate,
    held,
    read_action_repeat,
    with_heard,
    write_action_repeat,
)


def test_the_repeat_round_trips_and_defaults_to_every_step(tmp_path):
    assert read_action_repeat(tmp_path) == 1  # BC checkpoints and runs from before acting.json
    write_action_repeat(tmp_path, 2)
    assert read_action_repeat(tmp_path) == 2
    assert json.loads((tmp_path / ACTING).read_text()) == {"format": 1, "action_repeat": 2}
    (tmp_path / ACTING).write_text(json.dumps({"format": 7, "action_repeat": 2}))
    with pytest.raises(ValueError, match="format 7"):
        read_action_repeat(tmp_path)
    with pytest.raises(ValueError, match="action_repeat: 0"):
        write_action_repeat(tmp_path, 0)


def test_a_held_action_keeps_move_and_look_but_not_grab_or_speech():
    action = AvatarAction(move=3, look=(0.25, -0.5), grab=True, say="yes")
    assert held(action) == AvatarAction(move=3, look=(0.25, -0.5))


class _Scripted:
    """Stands in for a Policy: returns its actions in turn and keeps what it was shown."""

    checkpoint_sha256 = "abc"

    def __init__(self, actions):
        self.actions, self.seen = list(actions), []

    def act(self, observation, scene=None):
        self.seen.append(observation.heard)
        return self.actions.pop(0)

    def reset(self, prompt="", seed=None):
        pass


@dataclass(frozen=True)
class _Obs:
    """Stands in for an `AvatarObservation` (what a player reads of it here: its words)."""

    heard: str = ""


def test_with_heard_joins_earlier_words():
    assert with_heard(_Obs("duck"), "lift the").heard == "lift the duck"
    assert with_heard(_Obs(""), "lift").heard == "lift"
    same = _Obs("go")
    assert with_heard(same, "") is same


def test_a_repeating_player_acts_every_nth_step_and_hears_the_steps_between():
    a, b = AvatarAction(move=1, grab=True, say="hi"), AvatarAction(move=2, look=(0.5, 0.0))
    inner = _Scripted([a, b])
    player = RepeatingPlayer(inner, 2)
    got = [player.act(_Obs(h)) for h in ("", "lift the", "duck")]
    assert got == [a, held(a), b]
    assert inner.seen == ["", "lift the duck"]  # the held step's words reach the next acting step
    assert player.checkpoint_sha256 == "abc" and not player.due
    with pytest.raises(ValueError, match="repeat"):
        RepeatingPlayer(inner, 0)


def _observation(world):
    return world.reset(seed=3)["solver"]


def test_act_players_batches_the_due_policies_and_holds_the_others():
    from sim import Playroom, SimConfig

    torch.manual_seed(0)
    agent = Agent(TINY)
    for p in agent.heads.parameters():
        torch.nn.init.normal_(p, std=0.3)
    world = Playroom(SimConfig(rendered_roles=("solver",)))
    try:
        observation = _observation(world)
        plain = Policy(agent, seed=1, condense_noops=None)
        slow, alone = (RepeatingPlayer(Policy(agent, seed=2, condense_noops=None), 2) for _ in range(2))
        slow_actions = []
        for _ in range(4):
            together = act_players([plain, slow], [observation, observation])
            assert together[1] == alone.act(observation)  # batched or alone, the same actions
            slow_actions.append(together[1])
            observation = world.step({"solver": together[0]})["solver"]
        assert slow_actions[1::2] == [held(a) for a in slow_actions[::2]]
    finally:
        world.close()


def test_probes_play_a_checkpoint_that_says_so_at_its_rate(tmp_path):
    from training.probe_eval import ProbeJob, _start, make_solver

    torch.manual_seed(0)
    agent = Agent(TINY)
    for p in agent.heads.parameters():
        torch.nn.init.normal_(p, std=0.3)
    save_agent(agent, tmp_path / "bc")
    save_agent(agent, tmp_path / "gail")
    write_action_repeat(tmp_path / "gail", 2)
    rng = np.random.default_rng(0)
    assert isinstance(make_solver(str(tmp_path / "bc"), rng), Policy)
    assert isinstance(make_solver(str(tmp_path / "gail"), rng), RepeatingPlayer)
    assert isinstance(at_trained_rate(Policy(agent), tmp_path / "bc"), Policy)
    # A probe episode as `play_probes` plays it: the solver's actions come in held pairs.
    episode = _start(ProbeJob("go", 0, 0, str(tmp_path / "gail")))
    run, played = episode.run, []
    for _ in range(8):
        assert run.observe()
        (action,) = act_players([episode.solver], [run.observations["solver"]])
        played.append(action)
        run.step({"setter": episode.setter.act(run.observations["setter"], run.scene), "solver": action})
    assert [held(a) for a in played[::2]] == played[1::2]
    assert any(a.move or a.look != (0.0, 0.0) for a in played)
