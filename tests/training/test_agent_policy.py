"""Policy: plays a real Playroom deterministically, forms utterances from per-step words, and its checkpoint
round-trips exactly."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from sim import Playroom, SimConfig
from sim.actions import AvatarAction
from training.agent.configuration import TINY
from training.agent.inputs import TextBuffer, steps_since_op
from training.agent.modeling import Agent
from training.agent.policy import Policy, act_batch, load_agent


@pytest.fixture(scope="module")
def world():
    return Playroom(SimConfig(rendered_roles=("solver",)))


def _play(world, policy, steps=6, seed=0):
    obs = world.reset(seed=0)
    policy.reset(seed=seed)
    actions = []
    for _ in range(steps):
        action = policy.act(obs["solver"])
        actions.append(action)
        obs = world.step({"solver": action})
    return actions


def _agent(seed=0):
    torch.manual_seed(seed)
    agent = Agent(TINY)
    with torch.no_grad():  # an untrained agent's heads are uniform: make them act often enough to see it
        agent.heads.look_noop[-1].bias.copy_(torch.tensor([-2.0, 2.0]))
        agent.heads.key_noop[-1].bias.copy_(torch.tensor([-2.0, 2.0]))
    return agent


def test_policy_plays_a_playroom_deterministically(world):
    policy = Policy(_agent(), seed=3)
    first = _play(world, policy, seed=3)
    again = _play(world, policy, seed=3)
    assert first == again
    assert any(a.move != 0 for a in first) and any(a.look != (0.0, 0.0) for a in first)
    assert _play(world, policy, seed=4) != first


def test_checkpoint_round_trips_exactly(tmp_path, world):
    policy = Policy(_agent(1), seed=0)
    sha = policy.save(tmp_path / "ckpt")
    loaded = Policy.load(tmp_path / "ckpt", seed=0)
    assert loaded.checkpoint_sha256 == sha and len(sha) == 64
    assert loaded.config == policy.config
    original, restored = policy.agent.state_dict(), loaded.agent.state_dict()
    assert original.keys() == restored.keys()
    for name, tensor in original.items():
        torch.testing.assert_close(restored[name], tensor, rtol=0, atol=0)
    assert loaded.agent.heads.word.embedding.weight is loaded.agent.embedding.weight  # still tied
    assert _play(world, loaded) == _play(world, policy)
    agent, _ = load_agent(tmp_path / "ckpt")
    assert not agent.training


def test_missing_checkpoint_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="model.safetensors"):
        Policy.load(tmp_path)


def test_words_are_said_as_one_utterance(world):
    agent = _agent()
    with torch.no_grad():
        agent.heads.lang_noop[-1].bias.copy_(torch.tensor([-30.0, 30.0]))  # always speak
    policy = Policy(agent, seed=0)
    said = [a.say for a in _play(world, policy, steps=TINY.text_tokens + 1)]
    assert said[: TINY.text_tokens - 1] == [""] * (TINY.text_tokens - 1)
    assert len(said[TINY.text_tokens - 1].split()) == TINY.text_tokens  # flushed at 16 pending words
    with torch.no_grad():
        agent.heads.lang_noop[-1].bias.copy_(torch.tensor([30.0, -30.0]))  # never speak
    assert all(a.say == "" for a in _play(world, Policy(agent), steps=5))


def _yes_sayer(seed=0):
    """An agent that speaks on about half its steps, always the word "yes": its utterances are "yes",
    "yes yes", ..., so the same one comes again and again."""
    from sim import language

    agent = _agent(seed)
    yes = int(language.encode("yes", 1)[0])
    last = agent.heads.word.mlp[-1]
    with torch.no_grad():
        agent.heads.lang_noop[-1].bias.zero_()
        agent.heads.lang_noop[-1].weight.zero_()
        last.weight.zero_()
        last.bias.copy_(
            50.0 * agent.heads.word.embedding.weight[yes] / agent.heads.word.embedding.weight[yes].norm()
        )
    return agent


def test_utterances_without_a_new_word_are_held_until_the_other_player_speaks_and_the_agent_steps_the_same(
    world,
):
    agent = _yes_sayer()

    def play(say_repeats: bool, steps: int = 40, setter_at: int = 20):
        obs = world.reset(seed=0)
        policy = Policy(agent, seed=3, say_repeats=say_repeats)
        said = []
        for t in range(steps):
            action = policy.act(obs["solver"])
            said.append(action.say)
            setter = AvatarAction(say="are you sure" if t == setter_at else "")
            obs = world.step({"solver": action, "setter": setter})
        return said, policy

    free, _ = play(True)
    held, policy = play(False)
    utterances = [u for u in free if u]
    assert len(utterances) > len(set(utterances[:10]))  # the agent repeats itself
    expected, seen = [], set()
    for t, u in enumerate(free):
        if t == 21:  # the setter spoke at step 20: heard at 21, and repeats may be said again
            seen.clear()
        words = set(u.split())
        expected.append("" if words <= seen else u)
        seen |= words
    assert (
        held == expected
        and policy.repeats_held == sum(1 for a, b in zip(free, held, strict=True) if a and not b) > 0
    )


def test_rgb_must_be_rendered():
    world = Playroom(SimConfig(rendered_roles=("setter",)))
    obs = world.reset(seed=0)
    with pytest.raises(ValueError, match="rendered_roles"):
        Policy(_agent()).act(obs["solver"])


def test_text_buffer_keeps_the_last_words_heard():
    buffer = TextBuffer(4)
    buffer.extend([5, 6, 0, 0])
    buffer.extend([7, 8, 9])
    assert buffer.array().tolist() == [6, 7, 8, 9]
    buffer.clear()
    assert buffer.array().tolist() == [0, 0, 0, 0]


def test_steps_since_op_counts_from_episode_starts():
    ops = np.array([True, False, False, True, False, False])
    first = np.array([True, False, False, False, True, False])
    assert steps_since_op(ops, first).tolist() == [0, 0, 1, 2, 0, 1]


def _idle_agent():
    agent = _agent()
    with torch.no_grad():  # never act on its own: every step is a no-op unless something is heard
        for head in (agent.heads.look_noop, agent.heads.key_noop, agent.heads.lang_noop):
            head[-1].bias.copy_(torch.tensor([30.0, -30.0]))
    return agent


def test_idle_runs_are_condensed_as_the_training_data_is(world):
    """From the third idle step on, the memory and counters stay where the second left them (the BC data keeps
    two steps of each no-op run, `recordings.unroll.condense_noops`); a heard utterance moves them on."""
    obs = world.reset(seed=0)
    condensed, every = Policy(_idle_agent(), seed=0), Policy(_idle_agent(), seed=0, condense_noops=None)
    states = []
    for _ in range(8):
        for policy in (condensed, every):
            assert policy.act(obs["solver"]) == AvatarAction()
        states.append(tuple(t.clone() for t in condensed.state))
        obs = world.step({})
    assert condensed.counts.tolist() == [2, 2, 2] and every.counts.tolist() == [8, 8, 8]
    for later in states[2:]:
        for a, b in zip(later, states[1], strict=True):
            torch.testing.assert_close(a, b, rtol=0, atol=0)
    condensed.act(replace(obs["solver"], heard="go to the bed"))
    assert condensed.idle_run == 0 and condensed.counts.tolist() == [3, 3, 3]
    assert any(not torch.equal(a, b) for a, b in zip(condensed.state, states[-1], strict=True))


def test_condense_noops_must_keep_a_step():
    with pytest.raises(ValueError, match="condense_noops"):
        Policy(_agent(), condense_noops=0)


def test_policies_stepped_together_act_as_each_would_alone(world):
    """act_batch: one forward for several policies; each row samples its own generator's draws."""
    agent = _agent(2)
    rooms = [Playroom(SimConfig(rendered_roles=("solver",))) for _ in range(3)]

    def play(together: bool):
        policies = [Policy(agent, seed=10 + i) for i in range(3)]
        observations = [room.reset(seed=i) for i, room in enumerate(rooms)]
        actions = []
        for _ in range(8):
            rows = [obs["solver"] for obs in observations]
            if together:
                step = act_batch(policies, rows)
            else:
                step = [policy.act(row) for policy, row in zip(policies, rows, strict=True)]
            actions.append(step)
            observations = [room.step({"solver": action}) for room, action in zip(rooms, step, strict=True)]
        return actions, [policy.state for policy in policies]

    alone, alone_states = play(together=False)
    together, together_states = play(together=True)
    assert together == alone
    assert len({a for step in alone for a in step}) > 3  # the rows really act, and differently
    for mine, theirs in zip(together_states, alone_states, strict=True):
        torch.testing.assert_close(mine.h, theirs.h)
        torch.testing.assert_close(mine.c, theirs.c)


def test_act_batch_refuses_mismatched_rows(world):
    obs = world.reset(seed=0)["solver"]
    one, other = Policy(_agent(), seed=0), Policy(_agent(), seed=0)
    with pytest.raises(ValueError, match="2 policies but 1 observations"):
        act_batch([one, Policy(one.agent)], [obs])
    with pytest.raises(ValueError, match="share one Agent"):
        act_batch([one, other], [obs, obs])
    with pytest.raises(ValueError, match="appears twice"):
        act_batch([one, one], [obs, obs])
    assert act_batch([], []) == []


def test_a_checkpoint_rewritten_in_place_is_loaded_afresh(tmp_path):
    """load_policy caches weights per directory and version: a rewritten checkpoint (the GAIL probe actor
    saves each agent version into one directory) is played, not the first version loaded."""
    import time

    from training.agent.policy import save_agent
    from training.policies import load_policy

    save_agent(_agent(0), tmp_path)
    first = load_policy(str(tmp_path))
    assert load_policy(str(tmp_path)).agent is first.agent  # read once, shared (act_batch needs that)
    time.sleep(0.05)  # a later modification time even on coarse filesystem clocks
    sha = save_agent(_agent(1), tmp_path)
    second = load_policy(str(tmp_path))
    assert second.checkpoint_sha256 == sha != first.checkpoint_sha256
    expected = _agent(1).state_dict()
    for name, tensor in second.agent.state_dict().items():
        torch.testing.assert_close(tensor, expected[name], rtol=0, atol=0)
