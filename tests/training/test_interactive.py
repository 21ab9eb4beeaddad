"""Interactive training without Ray: online unrolls in IMPALA's layout with the LSTM state at their start,
setter replay from a recording, and both learner steps (BC + V-trace, GAIL-only, DAgger; LM + GAIL); the
paper's settings: a ratio per policy head, a 15 Hz actor, the discriminator's context across unrolls."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
import torch

from recordings.reader import SessionReader
from recordings.unroll import UnrollConfig
from sim import language
from training.agent.configuration import TINY, make_config
from training.agent.data import UnrollDataset, collate
from training.agent.heads import action_log_prob
from training.agent.inputs import PAD_ID
from training.agent.modeling import Agent
from training.generate import GenerateConfig, generate, session_of
from training.rl.config import GailTrainConfig
from training.rl.discriminator import Discriminator
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS
from training.rl.interactive import (
    CONTEXT_KEYS,
    DISC_KEYS,
    POLICY_HEADS,
    ActorConfig,
    DemoBatch,
    LearnerConfig,
    OnlineActor,
    SetterReplay,
    _pad_actions,
    agent_learner_step,
    demo_context,
    disc_inputs,
    head_log_probs,
    reward_learner_step,
    stack_contexts,
    stack_unrolls,
    start_value_at_chance,
    value_at_chance,
)

T = 6


@pytest.fixture(scope="module")
def episodes(tmp_path_factory):
    root = tmp_path_factory.mktemp("rl_demos")
    generate(
        GenerateConfig(out=str(root), episodes=2, seed=0, prompts=("lift",), max_seconds=10), progress=False
    )
    return list(SessionReader(root / session_of(0)))


@pytest.fixture(scope="module")
def unrolls(episodes):
    torch.manual_seed(0)
    agent, model = Agent(TINY), Discriminator(DISCRIMINATOR_PRESETS["tiny"])
    # 16 observation steps: episodes of 8 agent steps at the default (the paper's) action repeat 2.
    actor = OnlineActor(ActorConfig(unroll=T, episode_steps=16, dagger=True, seed=3), agent, model)
    out = [actor.unroll() for _ in range(3)]
    actor.close()
    return agent, model, out


def test_unrolls_have_a_bootstrap_step_and_the_lstm_state_at_their_start(unrolls):
    agent, _, (a, b, _) = unrolls
    assert a["rgb"].shape[0] == T + 1 and a["move"].shape == (T,) and a["reward"].shape == (T,)
    assert a["first"][0] and not a["first"][1:].any()
    assert b["first"].tolist() == [False, False, True, False, False, False, False]  # episodes of 8 steps
    assert ActorConfig().action_repeat == 2
    for key in ("rgb", "other", "prev_word", "step_features", "first"):
        np.testing.assert_array_equal(a[key][T], b[key][0])  # the bootstrap step begins the next unroll
    batch = stack_unrolls([a])
    output = agent(batch.inputs, batch.state)
    first_t = type(batch.inputs)(*(x[:, :T] for x in batch.inputs))
    state = agent(first_t, batch.state).state
    torch.testing.assert_close(state.h[0], torch.from_numpy(b["h"]), rtol=0, atol=1e-6)
    heads = agent.policy(output, batch.inputs, _pad_actions(batch.actions))
    torch.testing.assert_close(action_log_prob(heads)[:, :T], batch.behaviour_log_prob, rtol=0, atol=1e-5)
    assert (a["reward"] > 0).all()  # softplus: the GAIL reward is positive


def test_setter_replay_rebuilds_the_room_and_replays_the_setter(episodes):
    torch.manual_seed(0)
    episode = episodes[0]
    actor = OnlineActor(
        ActorConfig(unroll=T, episode_steps=10_000, setter_replay=True, seed=1),
        Agent(TINY),
        Discriminator(DISCRIMINATOR_PRESETS["tiny"]),
        [episode],
    )
    assert actor.world.spec.to_json() == episode.start.roomspec_json
    recorded = episode.table(["setter.pos_m", "setter.yaw_rad"])
    actor.unroll()
    actor.unroll()
    steps = actor.world.step_count
    pos = np.asarray(recorded.column("setter.pos_m").to_pylist()[steps], np.float32)[:2]
    yaw = recorded.column("setter.yaw_rad").to_pylist()[steps]
    np.testing.assert_allclose(actor.world.pose("setter").pos_m, pos, atol=0.05)
    assert actor.world.pose("setter").yaw_rad == pytest.approx(yaw, abs=0.05)
    actor.close()


def _actor_unrolls(envs, count, episodes=None):
    torch.manual_seed(0)
    agent, model = Agent(TINY), Discriminator(DISCRIMINATOR_PRESETS["tiny"])
    config = ActorConfig(unroll=T, episode_steps=16, seed=3, envs=envs, setter_replay=episodes is not None)
    actor = OnlineActor(config, agent, model, episodes)
    out = [actor.unroll() for _ in range(count)]
    actor.close()
    return agent, out


@pytest.mark.parametrize("replay", [False, True], ids=["interactive", "setter-replay"])
def test_an_actor_plays_several_rooms_in_one_batch(episodes, replay):
    """envs rooms side by side: each round gives one unroll per room, each room's unrolls chain, every row
    is recorded as its own policy acted, and room 0 plays what a one-room actor plays."""
    demos = episodes if replay else None
    agent, out = _actor_unrolls(3, 6, demos)
    _, alone = _actor_unrolls(1, 2, demos)
    for room in range(3):
        first, second = out[room], out[room + 3]
        for key in ("rgb", "other", "prev_word", "step_features", "first"):
            np.testing.assert_array_equal(first[key][T], second[key][0])
    assert not np.array_equal(out[0]["rgb"], out[1]["rgb"])  # the rooms differ
    for key in ("rgb", "move", "look", "word", "first"):  # room 0 is the one-room actor's room
        np.testing.assert_array_equal(out[0][key], alone[0][key])
        np.testing.assert_array_equal(out[3][key], alone[1][key])
    batch = stack_unrolls(out[:3])
    heads = agent.policy(agent(batch.inputs, batch.state), batch.inputs, _pad_actions(batch.actions))
    torch.testing.assert_close(action_log_prob(heads)[:, :T], batch.behaviour_log_prob, rtol=0, atol=1e-5)
    _, again = _actor_unrolls(3, 6, demos)
    for mine, theirs in zip(out, again, strict=True):  # deterministic in the seed
        for key in mine:
            np.testing.assert_array_equal(mine[key], theirs[key])


def _bc_batch(episodes, batch):
    dataset = UnrollDataset(episodes, UnrollConfig(length=T, role="solver"))
    items = [dataset[i % len(dataset)] for i in range(batch)]
    return collate(items, dataset.candidates, torch.Generator().manual_seed(0))


def _demo_batch(episodes, batch, context_steps):
    """A reward-model demonstration batch of strided solver unrolls with the steps before each."""
    config = UnrollConfig(length=T, role="solver", condense_noops=False, stride=2)
    dataset = UnrollDataset(episodes, config)
    picks = [i % len(dataset) for i in range(1, batch + 1)]
    items = [dataset[i] for i in picks]
    contexts = stack_contexts([demo_context(dataset, i, context_steps) for i in picks])
    return DemoBatch(collate(items, dataset.candidates, torch.Generator().manual_seed(0)), contexts)


def _changed(module, before):
    return any(not torch.equal(before[k], v) for k, v in module.state_dict().items())


def test_the_agent_learner_takes_a_bc_and_an_rl_batch(episodes, unrolls):
    torch.manual_seed(0)
    agent = Agent(TINY).train()
    optimizer = torch.optim.Adam(agent.parameters(), lr=1e-3, betas=(0.0, 0.999))
    online, bc = stack_unrolls(unrolls[2][:2]), _bc_batch(episodes, 2)
    before = {k: v.clone() for k, v in agent.state_dict().items()}
    terms = agent_learner_step(agent, optimizer, LearnerConfig(), bc, online)
    assert _changed(agent, before)
    for key in ("bc/motor", "lm", "rl/policy_gradient", "rl/baseline", "rl/entropy", "dagger/bc", "total"):
        assert np.isfinite(terms[key]), key
    gail_only = agent_learner_step(
        agent, optimizer, LearnerConfig(bc=False), bc, online._replace(expert=None)
    )
    assert "bc/motor" not in gail_only and "rl/policy_gradient" in gail_only and "dagger/bc" not in gail_only
    dagger_only = agent_learner_step(agent, optimizer, LearnerConfig(bc=False, rl=False), None, online)
    assert set(dagger_only) == {"dagger/bc", "total"}


def test_the_reward_learner_takes_a_demonstration_and_an_agent_batch(episodes, unrolls):
    torch.manual_seed(0)
    model = Discriminator(DISCRIMINATOR_PRESETS["tiny"]).train()
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3, betas=(0.9, 0.999))
    before = {k: v.clone() for k, v in model.state_dict().items()}
    online = stack_unrolls(unrolls[2][:2])
    demo = _demo_batch(episodes, 2, model.config.context_steps)
    terms = reward_learner_step(model, optimizer, demo, online, torch.Generator().manual_seed(0))
    assert _changed(model, before)
    assert terms["rm/total"] == pytest.approx(terms["rm/lm"] + 0.01 * terms["rm/gail"], rel=1e-5)
    # Both sides' buffers reach back alike, or the discriminator could tell them apart by it.
    with pytest.raises(ValueError, match="context for one side only"):
        reward_learner_step(model, optimizer, demo.batch, online, torch.Generator().manual_seed(0))
    cut = reward_learner_step(
        model, optimizer, demo.batch, online._replace(context=None), torch.Generator().manual_seed(0)
    )
    assert np.isfinite(cut["rm/total"])


def test_gail_configs_validate_and_name_the_field(tmp_path):
    with pytest.raises(ValueError, match="setter_replay"):
        GailTrainConfig(data=("x",), out="y", setter_replay=1.5)
    with pytest.raises(ValueError, match="nothing would train"):
        GailTrainConfig(data=("x",), out="y", bc=False, rl=False)
    with pytest.raises(ValueError, match="discriminator"):
        GailTrainConfig(data=("x",), out="y", discriminator="huge")
    with pytest.raises(ValueError, match=r"stall_timeout_s: -1.0; need seconds >= 0"):
        GailTrainConfig(data=("x",), out="y", stall_timeout_s=-1.0)
    path = tmp_path / "c.yaml"
    path.write_text("kind: gail\ndata: [x]\nout: y\nstep: 3\n")
    with pytest.raises(ValueError, match="unknown fields"):
        GailTrainConfig.from_yaml(path)
    config = GailTrainConfig(data=("x",), out="y", setter_replay=0.5, online_actors=2)
    assert config.replay_actors == 1
    assert GailTrainConfig.from_dict(json.loads(json.dumps(config.to_dict()))) == config


@pytest.mark.parametrize("name", ["bg", "bga", "bgra", "ga", "dagger"])
def test_the_ablation_configs_are_the_papers_agents(name):
    config = GailTrainConfig.from_yaml(f"configs/train/{name}_small.yaml")
    agent = make_config(config.preset, config.variant, **config.agent)
    disc = config.discriminator_config()
    expected = {  # (BC, RL, setter replay, aux on the agent, LM on the reward model, DAgger)
        "bg": (True, True, 0.0, False, False, False),
        "bga": (True, True, 0.0, True, True, False),
        "bgra": (True, True, 0.5, True, True, False),
        "ga": (False, True, 0.0, False, True, False),
        "dagger": (True, False, 1.0, True, True, True),
    }[name]
    got = (config.bc, config.rl, config.setter_replay, agent.lm_weight > 0, disc.lm_weight > 0, config.dagger)
    assert got == expected


def test_the_reward_model_init_arm_copies_the_bundled_policys_encoder():
    from training.rl.discriminator import Discriminator, init_from_policy

    config = GailTrainConfig.from_yaml("configs/experiments/finetune_bgra_small_50min_rminit.yaml")
    assert init_from_policy(Discriminator(config.discriminator_config()), config.reward_init_from)


def test_a_value_started_at_chance_makes_the_first_rl_update_on_a_chance_reward_zero(unrolls):
    from training.rl.discriminator import reward_from_logit

    # D = 1/2 (logit 0) is the reward ln 2 a step, so its discounted return is ln 2 / (1 - gamma).
    assert value_at_chance(0.9) == pytest.approx(float(reward_from_logit(torch.zeros(()))) / 0.1)
    online = stack_unrolls(unrolls[2][:2])
    online = online._replace(  # one episode throughout, the reward a reward model at chance gives
        inputs=online.inputs._replace(first=torch.zeros_like(online.inputs.first)),
        reward=torch.full_like(online.reward, math.log(2.0)),
        expert=None,
    )
    config = LearnerConfig(bc=False, gamma=0.9)
    terms = {}
    for at_chance in (False, True):
        torch.manual_seed(0)
        agent = Agent(TINY).train()
        if at_chance:
            start_value_at_chance(agent, 0.9)
        optimizer = torch.optim.Adam(agent.parameters(), lr=1e-3)
        terms[at_chance] = agent_learner_step(agent, optimizer, config, None, online)
    # A value head at 0 (as BC leaves it): every advantage is about +ln 2 / (1 - gamma) at the unroll's
    # start, a push towards whatever was sampled; at chance the advantages and the baseline error vanish.
    assert terms[False]["rl/policy_gradient"] > 1.0 and terms[False]["rl/baseline"] > 1.0
    assert abs(terms[True]["rl/policy_gradient"]) < 1e-4 and terms[True]["rl/baseline"] < 1e-8


def test_value_at_chance_needs_rl_and_a_discount_below_one():
    with pytest.raises(ValueError, match="value_at_chance"):
        GailTrainConfig(data=("x",), out="y", value_at_chance=True, rl=False, dagger=True)
    with pytest.raises(ValueError, match="value_at_chance"):
        GailTrainConfig(data=("x",), out="y", value_at_chance=True, gamma=1.0)
    with pytest.raises(ValueError, match="gamma"):
        value_at_chance(1.0)


# ------------------------------------------------------------------------- issue 29: the paper's settings
def test_the_policy_heads_partition_the_action_and_the_actor_records_each_heads_log_prob(unrolls):
    from training.agent.heads import ACTION_COMPONENTS

    grouped = [c for group in POLICY_HEADS.values() for c in group]
    assert sorted(grouped) == sorted(ACTION_COMPONENTS) and len(grouped) == len(set(grouped))
    assert list(POLICY_HEADS) == ["movement", "language"]
    agent, _, (a, b, _) = unrolls
    batch = stack_unrolls([a, b])
    assert batch.behaviour_log_prob_heads.shape == (2, T, 2)
    torch.testing.assert_close(
        batch.behaviour_log_prob_heads.sum(-1), batch.behaviour_log_prob, atol=1e-5, rtol=0
    )
    heads = agent.policy(agent(batch.inputs, batch.state), batch.inputs, _pad_actions(batch.actions))
    torch.testing.assert_close(
        head_log_probs(heads)[:, :T], batch.behaviour_log_prob_heads, rtol=0, atol=1e-5
    )


def test_per_head_and_joint_ratios_are_both_learner_options(unrolls):
    online = stack_unrolls(unrolls[2][:2])._replace(expert=None)
    terms = {}
    for ratios in ("per_head", "joint"):
        torch.manual_seed(0)
        agent = Agent(TINY).train()
        optimizer = torch.optim.Adam(agent.parameters(), lr=1e-3)
        terms[ratios] = agent_learner_step(
            agent, optimizer, LearnerConfig(bc=False, vtrace_ratios=ratios), None, online
        )
    assert {"rl/log_rho_movement", "rl/clipped_movement", "rl/clipped_language"} <= set(terms["per_head"])
    assert "rl/clipped_joint" in terms["joint"] and "rl/clipped_movement" not in terms["joint"]
    assert terms["per_head"]["rl/entropy"] == pytest.approx(terms["joint"]["rl/entropy"])  # same data
    assert LearnerConfig().vtrace_ratios == "per_head"
    with pytest.raises(ValueError, match="LearnerConfig.vtrace_ratios"):
        LearnerConfig(vtrace_ratios="per_component")
    with pytest.raises(ValueError, match="behaviour_log_prob_heads"):
        agent_learner_step(
            agent, optimizer, LearnerConfig(bc=False), None, online._replace(behaviour_log_prob_heads=None)
        )


class _SayOnStep:
    """A replayed setter that says `text` on observation step `step` and stands still otherwise."""

    name = "setter-replay"

    def __init__(self, step: int, text: str) -> None:
        self.step, self.text, self.t = step, text, 0

    def act(self, observation, scene):
        from sim.actions import AvatarAction

        t, self.t = self.t, self.t + 1
        return AvatarAction(say=self.text if t == self.step else "")


def test_the_actor_holds_each_action_for_action_repeat_observation_steps():
    from sim import language

    torch.manual_seed(0)
    agent, model = Agent(TINY), Discriminator(DISCRIMINATOR_PRESETS["tiny"])
    for p in agent.heads.parameters():  # a policy that moves, looks, grabs and speaks now and then
        torch.nn.init.normal_(p, std=0.3)
    actor = OnlineActor(ActorConfig(unroll=T, episode_steps=10_000, seed=5), agent, model)
    room = actor.rooms[0]
    room.setter = _SayOnStep(3, "lift the duck")  # observation step 3: the second of agent step 1's pair
    played, step = [], room.world.step

    def recording(actions):
        played.append(actions["solver"])
        return step(actions)

    room.world.step = recording
    unroll = actor.unroll()
    actor.close()
    assert len(played) == 2 * (T + 1) and room.world.step_count == 2 * (T + 1)
    for first, second in zip(played[::2], played[1::2], strict=True):
        assert (second.move, second.look) == (first.move, first.look)
        assert not second.grab and second.say == ""  # toggles and words act once
    assert any(a.move or a.look != (0.0, 0.0) for a in played[::2])
    # Words said on a held step reach the solver at its next agent step (agent step 2), not never.
    ids = [language.word_id(w) for w in ("lift", "duck")]
    assert not np.isin(ids, unroll["other"][1]).any() and np.isin(ids, unroll["other"][2]).all()


def test_online_unrolls_carry_the_steps_before_them_and_reward_as_one_sequence(unrolls):
    from training.rl.discriminator import RewardModel

    _, model, out = unrolls
    C = model.config.context_steps
    assert C == 16
    whole = {k: np.concatenate([u[k][:T] for u in out]) for k in DISC_KEYS}  # 3 unrolls, one stream
    for n, unroll in enumerate(out):
        assert {k: unroll[k].shape[0] for k in CONTEXT_KEYS} == dict.fromkeys(CONTEXT_KEYS, C)
        have = min(C, n * T)
        assert unroll["context_valid"].tolist() == [False] * (C - have) + [True] * have
        for k in DISC_KEYS:
            np.testing.assert_array_equal(unroll[f"context_{k}"][C - have :], whole[k][n * T - have : n * T])
    # The rewards the actor gave each unroll are those of the three unrolls scored as one sequence.
    stream = disc_inputs({k: torch.from_numpy(v)[None] for k, v in whole.items()})
    rewards = RewardModel(model).rewards(stream)[0].numpy()
    np.testing.assert_allclose(np.concatenate([u["reward"] for u in out]), rewards, rtol=1e-4, atol=1e-5)


def test_a_demonstration_context_is_the_tail_of_the_unrolls_before_it():
    def item(start, first_at=None, n=5):
        first = np.zeros(n, bool)
        if first_at is not None:
            first[first_at] = True
        return {
            "rgb": np.full((n, 2, 3, 3), 0, np.uint8)
            + np.arange(start, start + n, dtype=np.uint8)[:, None, None, None],
            "other": np.zeros((n, 4), np.int64),
            "prev_word": np.arange(start, start + n),
            "first": first,
            "valid": np.ones(n, bool),
        }

    items = [item(0, 0), item(5), item(10, 2)]
    context = demo_context(items, 2, 7)
    assert context["prev_word"].tolist() == [3, 4, 5, 6, 7, 8, 9] and context["valid"].all()
    assert context["first"].tolist() == [False] * 7 and context["rgb"][:, 0, 0, 0].tolist() == [
        3,
        4,
        5,
        6,
        7,
        8,
        9,
    ]
    start = demo_context(items, 1, 7)
    assert start["valid"].tolist() == [False, False] + [True] * 5 and start["first"].tolist()[2] is True
    assert not demo_context(items, 0, 7)["valid"].any()
    assert stack_contexts([context, start]).rgb.shape == (2, 7, 2, 3, 3)


def test_the_paper_configs_use_the_papers_four_settings_and_the_measured_arms_keep_theirs():
    for name in ("bg", "bga", "bgra", "ga", "dagger"):
        config = GailTrainConfig.from_yaml(f"configs/train/{name}_small.yaml")
        disc = config.discriminator_config()
        assert (config.action_repeat, config.stride_mode, config.vtrace_ratios) == (2, "skip", "per_head")
        assert (disc.history, disc.history_stride, disc.carry_history, disc.window) == (9, 2, True, 17)
    defaults = GailTrainConfig(data=("x",), out="y")
    assert (defaults.action_repeat, defaults.stride_mode, defaults.vtrace_ratios) == (2, "skip", "per_head")
    from pathlib import Path

    from training.rl.config import config_kind

    paper = Path("configs/experiments/finetune_bgra_small_50min_paper.yaml")  # issue 29's arm
    arms = [
        p
        for p in sorted(Path("configs/experiments").glob("finetune_*.yaml"))
        if config_kind(p) == "gail" and p != paper
    ]
    assert len(arms) == 10
    config = GailTrainConfig.from_yaml(paper)
    disc = config.discriminator_config()
    assert (config.action_repeat, config.stride_mode, config.vtrace_ratios) == (2, "skip", "per_head")
    assert (disc.history, disc.history_stride, disc.carry_history, config.time_budget_s) == (9, 2, True, 3000)
    for path in arms:  # measured before issue 29: they reproduce what was measured
        config = GailTrainConfig.from_yaml(path)
        disc = config.discriminator_config()
        assert (config.action_repeat, config.vtrace_ratios, disc.history, disc.carry_history) == (
            1,
            "joint",
            8,
            False,
        )


def test_the_new_gail_fields_validate_and_name_the_field():
    from recordings import unroll
    from training.rl import config

    assert config.STRIDE_MODES == unroll.STRIDE_MODES
    with pytest.raises(ValueError, match="GailTrainConfig.action_repeat"):
        GailTrainConfig(data=("x",), out="y", action_repeat=0)
    with pytest.raises(ValueError, match="GailTrainConfig.stride_mode"):
        GailTrainConfig(data=("x",), out="y", stride_mode="every_other")
    with pytest.raises(ValueError, match="merge"):
        GailTrainConfig(data=("x",), out="y", stride_mode="merge", action_repeat=3)
    with pytest.raises(ValueError, match="GailTrainConfig.vtrace_ratios"):
        GailTrainConfig(data=("x",), out="y", vtrace_ratios="per_component")


def test_a_run_saved_before_these_settings_resumes_with_the_settings_it_trained_with():
    from training.rl.distributed import _with_legacy_settings

    old = {"data": ["x"], "out": "y", "discriminator_overrides": {"lm_weight": 0.0}}
    config = GailTrainConfig.from_dict(_with_legacy_settings(old))
    disc = config.discriminator_config()
    assert (config.action_repeat, config.vtrace_ratios, disc.history, disc.carry_history, disc.lm_weight) == (
        1,
        "joint",
        8,
        False,
        0.0,
    )
    new = GailTrainConfig(data=("x",), out="y").to_dict()
    assert _with_legacy_settings(new) == new


def _tiny_gail(root, episodes_dir, **fields):
    return GailTrainConfig(
        data=(str(episodes_dir),),
        out=str(root),
        preset="tiny",
        discriminator="tiny",
        unroll=T,
        batch_size=2,
        **fields,
    )


def test_the_dataset_actor_strides_demonstrations_as_the_agent_acts(episodes, tmp_path):
    from training.rl.distributed import DatasetActor

    session = episodes[0].path.parent
    lengths = [e.num_steps for e in episodes]
    valid = {}
    for repeat in (1, 2):
        actor = DatasetActor(_tiny_gail(tmp_path / str(repeat), session, action_repeat=repeat), 0)
        valid[repeat] = sum(int(item["valid"].sum()) for item in actor.solver_full)
        demo = actor._batch([actor.solver_full], actor.context_steps)
        assert isinstance(demo, DemoBatch) and demo.context.rgb.shape[:2] == (2, 16)
    assert valid == {1: sum(lengths), 2: sum((n + 1) // 2 for n in lengths)}


def test_agent_checkpoints_record_the_action_repeat_so_probes_play_them_at_it(episodes, tmp_path):
    from training.probe_eval import make_solver
    from training.rl.action_repeat import RepeatingPlayer, read_action_repeat
    from training.rl.distributed import AgentLearner

    for repeat in (1, 2):
        learner = AgentLearner(
            _tiny_gail(tmp_path / str(repeat), "unused", action_repeat=repeat), resume=False
        )
        directory = learner._save(0.0)
        assert read_action_repeat(directory) == repeat
        solver = make_solver(str(directory), np.random.default_rng(0))
        assert isinstance(solver, RepeatingPlayer) == (repeat == 2)


def test_bf16_learners_compute_the_same_losses_on_the_same_weights(episodes, unrolls):
    """bfloat16 autocast rounds the learners' forward passes; the V-trace terms and every loss stay close to
    float32's on the same weights and batches."""
    online, bc = stack_unrolls(unrolls[2][:2]), _bc_batch(episodes, 2)
    terms = {}
    for bf16 in (False, True):
        torch.manual_seed(0)
        agent = Agent(TINY).train()
        optimizer = torch.optim.Adam(agent.parameters(), lr=1e-3, betas=(0.0, 0.999))
        terms[bf16] = agent_learner_step(agent, optimizer, LearnerConfig(bf16=bf16), bc, online)
    for key in ("bc/motor", "lm", "rl/baseline", "rl/entropy", "dagger/bc", "total"):
        assert terms[True][key] == pytest.approx(terms[False][key], rel=0.03, abs=1e-3), key
    rm = {}
    for bf16 in (False, True):
        torch.manual_seed(0)
        model = Discriminator(DISCRIMINATOR_PRESETS["tiny"]).train()
        optimizer = torch.optim.Adam(model.parameters(), lr=1e-3, betas=(0.9, 0.999))
        demo = _demo_batch(episodes, 2, model.config.context_steps)
        rm[bf16] = reward_learner_step(model, optimizer, demo, online, torch.Generator().manual_seed(0), bf16)
    assert rm[True]["rm/total"] == pytest.approx(rm[False]["rm/total"], rel=0.03)


def test_the_dagger_expert_words_its_answers_as_configured():
    from sim.scripted import config as scripted_config
    from training.rl import config
    from training.rl.interactive import _ExpertLabels

    assert config.ANSWER_FORMS == scripted_config.ANSWER_FORMS
    assert GailTrainConfig(data=("x",), out="y").dagger_answers == "word"
    with pytest.raises(ValueError, match="GailTrainConfig.dagger_answers: 'essay'; allowed: phrase, word"):
        GailTrainConfig(data=("x",), out="y", dagger_answers="essay")
    for form in ("word", "phrase"):
        expert = _ExpertLabels(np.random.default_rng(0), form)
        assert expert.solver.config.answer_form == form
    # Measured with phrase answers before the field existed: the arm keeps them.
    pinned = GailTrainConfig.from_yaml("configs/experiments/finetune_dagger_small.yaml")
    assert pinned.dagger_answers == "phrase"


class _AnsweringSolver:
    """Stands in for the expert's scripted solver: an instruction from step 1, the answer said at step 3."""

    role = "solver"

    def __init__(self):
        self.instruction = None
        self.question = object()

    def reset(self):
        self.instruction = None

    def act(self, observation, scene):
        from sim.actions import AvatarAction

        if scene.step >= 1:
            self.instruction = self.question
        return AvatarAction(say="red" if scene.step == 3 else "")


def _expert_words(until_said, agent_says_at=None, new_question_at=None):
    from types import SimpleNamespace

    from training.rl.interactive import _ExpertLabels

    expert = _ExpertLabels(np.random.default_rng(0), "word", until_said)
    expert.solver = _AnsweringSolver()
    words, transcript = [], []
    for step in range(8):
        if step == agent_says_at:
            transcript.append((step, "solver", "it is red"))
        if step == new_question_at:
            expert.solver.question = object()
        words.append(expert.label(None, SimpleNamespace(step=step, transcript=tuple(transcript)))[3])
    return ["red" if w == language.word_id("red") else "-" if w == PAD_ID else w for w in words]


def test_the_dagger_expert_answers_until_the_agent_has_said_it_when_configured():
    assert _expert_words(False) == ["-", "-", "-", "red", "-", "-", "-", "-"]  # once, as its plan says it
    assert _expert_words(True) == ["-", "-", "-", "red", "red", "red", "red", "red"]
    assert _expert_words(True, agent_says_at=5) == ["-", "-", "-", "red", "red", "-", "-", "-"]
    assert _expert_words(True, agent_says_at=2) == [
        "-",
        "-",
        "-",
        "red",
        "red",
        "red",
        "red",
        "red",
    ]  # before
    assert _expert_words(True, new_question_at=6) == ["-", "-", "-", "red", "red", "red", "-", "-"]
    assert not GailTrainConfig(data=("x",), out="y").dagger_answer_until_said


def test_a_replayed_episode_ends_with_its_recording_unless_configured_to_run_on(episodes):
    agent, model = Agent(TINY), Discriminator(DISCRIMINATOR_PRESETS["tiny"])
    shortest = min(episodes, key=lambda e: len(SetterReplay(e)))
    recording = len(SetterReplay(shortest))
    limit = recording + 40
    for ends, want in ((True, recording), (False, limit)):
        config = ActorConfig(setter_replay=True, episode_steps=limit, replay_ends_with_recording=ends)
        actor = OnlineActor(config, agent, model, [shortest])
        room = actor.rooms[0]
        assert room.limit == want
        if not ends:  # past its recording the replayed setter stands still and the episode goes on
            room.setter.t = room.episode_step = recording
            actor._step()
            actor._step()
            assert room.episode_step == recording + 2 * config.action_repeat and actor.episodes == 0
        actor.close()
    assert GailTrainConfig(data=("x",), out="y").replay_ends_with_recording
    # `make dagger-runon-vs-bc`'s arm is `make dagger-vs-bc`'s but for this field (and where it is written)
    measured = GailTrainConfig.from_yaml("configs/experiments/dagger_from_w.yaml")
    runon = GailTrainConfig.from_yaml("configs/experiments/dagger_from_w_runon.yaml")
    assert not runon.replay_ends_with_recording
    assert replace(runon, out=measured.out, replay_ends_with_recording=True) == measured
    # `make dagger-condense-vs-bc`'s is the run-on arm's but for condensing (and where it is written)
    condense = GailTrainConfig.from_yaml("configs/experiments/dagger_from_w_condense.yaml")
    assert replace(condense, out=runon.out, online_condense_noops=None) == runon
    assert condense.online_condense_noops == 2
    answers = GailTrainConfig.from_yaml("configs/experiments/dagger_from_w_answers.yaml")
    assert replace(answers, out=condense.out, dagger_answer_until_said=False) == condense
    # `make dagger-watch-vs-bundled`'s starts from the bundled policy, the expert fetching as its data does
    watch = GailTrainConfig.from_yaml("configs/experiments/dagger_from_default_watch.yaml")
    assert watch.init_from == "training/policies/default" and watch.dagger_fetch == "watch"
    assert watch.data == ("runs/demos_watch",)
    assert replace(
        watch, out=answers.out, init_from=answers.init_from, dagger_fetch="walk-then-aim", data=answers.data
    ) == replace(answers, time_budget_s=watch.time_budget_s)


def test_the_dagger_expert_fetches_as_configured():
    from sim.scripted import config as scripted_config
    from training.rl import config
    from training.rl.interactive import _ExpertLabels

    assert config.FETCH_STYLES == scripted_config.FETCH_STYLES
    assert GailTrainConfig(data=("x",), out="y").dagger_fetch == "walk-then-aim"
    assert ActorConfig().dagger_fetch == "walk-then-aim"
    with pytest.raises(
        ValueError, match="GailTrainConfig.dagger_fetch: 'run'; allowed: walk-then-aim, watch"
    ):
        GailTrainConfig(data=("x",), out="y", dagger_fetch="run")
    for fetch in config.FETCH_STYLES:
        expert = _ExpertLabels(np.random.default_rng(0), "word", fetch=fetch)
        assert expert.solver.config.fetch == fetch
        assert expert.solver._body.watch_fetch is (fetch == "watch")


def _idle_agent():
    """A tiny agent whose no-op heads mostly say "no-op" (each acts with p ~ 0.12): it idles in runs, as
    an undertrained clone does."""
    torch.manual_seed(0)
    agent = Agent(TINY)
    with torch.no_grad():
        for head in (agent.heads.look_noop, agent.heads.key_noop, agent.heads.lang_noop):
            head[-1].weight.zero_()
            head[-1].bias.copy_(torch.tensor([1.0, -1.0]))
    return agent


def test_a_condensing_actor_leaves_the_condensed_idle_steps_out_of_its_unrolls(episodes):
    """With `condense_noops` the solver plays as in the probes (its memory skips idle runs past their
    second step) and those steps are not recorded; the expert still watches every step; a learner replaying
    an unroll from its recorded state ends in the memory the actor had."""
    model = Discriminator(DISCRIMINATOR_PRESETS["tiny"])
    played = {}
    for condense in (None, 2):
        agent = _idle_agent()
        config = ActorConfig(
            unroll=T, episode_steps=400, setter_replay=True, dagger=True, seed=2, condense_noops=condense
        )
        actor = OnlineActor(config, agent, model, episodes)
        room, seen = actor.rooms[0], []
        label = room.expert.label
        room.expert.label = lambda o, s, label=label, seen=seen: seen.append(1) or label(o, s)
        a, b = actor.unroll(), actor.unroll()
        played[condense] = len(seen)
        assert room.world.step_count == 2 * len(seen)  # the expert labelled every agent step
        for key in ("rgb", "other", "prev_word", "step_features", "first"):
            np.testing.assert_array_equal(a[key][T], b[key][0])  # the bootstrap step begins the next unroll
        assert not b["first"].any()  # one episode: the memory carries from a into b
        batch = stack_unrolls([a])
        first_t = type(batch.inputs)(*(x[:, :T] for x in batch.inputs))
        state = agent(first_t, batch.state).state
        torch.testing.assert_close(state.h[0], torch.from_numpy(b["h"]), rtol=0, atol=1e-6)
        actor.close()
    assert played[None] == 2 * T + 1  # every agent step recorded
    assert played[2] > played[None]  # more steps played than recorded: the condensed ones


def test_online_condensing_is_for_dagger_without_rl_and_validates():
    assert GailTrainConfig(data=("x",), out="y").online_condense_noops is None
    GailTrainConfig(data=("x",), out="y", rl=False, dagger=True, setter_replay=1.0, online_condense_noops=2)
    with pytest.raises(ValueError, match="online_condense_noops: needs rl: false"):
        GailTrainConfig(data=("x",), out="y", online_condense_noops=2)
    with pytest.raises(ValueError, match="online_condense_noops: 0; need None or a positive integer"):
        GailTrainConfig(data=("x",), out="y", rl=False, dagger=True, online_condense_noops=0)
    with pytest.raises(ValueError, match="ActorConfig.condense_noops: True"):
        ActorConfig(condense_noops=True)
