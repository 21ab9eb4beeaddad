"""The evaluation model: input shapes, balanced batches, the ELM loss at chance, learning a separable set."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import torch
from eval_model_testlib import synthetic_examples

from training.evaluation.configuration import EvalModelConfig, preset
from training.evaluation.data import Examples, select_frames, success_frame_index
from training.evaluation.metrics import balanced_accuracy, best_threshold, r_squared, reliability_bins
from training.evaluation.modeling import EvalModel, losses, shifted_instructions
from training.evaluation.trainer import BalancedBatches, TrainEvalModelConfig, load, predict, score, train


def test_paper_sizes_and_sequence_length():
    paper = preset("paper")
    assert (paper.d_model, paper.heads, paper.layers, paper.mlp_hidden) == (512, 16, 16, (512, 512))
    assert paper.sequence_length == 60  # 32 frames + 16 + 10 words + 2 dummies (appendix)
    with pytest.raises(ValueError, match="heads"):
        EvalModelConfig(d_model=100, heads=16)
    with pytest.raises(ValueError, match="preset"):
        preset("huge")


def test_forward_shapes_and_config_round_trip():
    config = preset("tiny", success_frame_head=True)
    assert EvalModelConfig.from_dict(config.to_dict()) == config
    model = EvalModel(config)
    frames = torch.randint(0, 255, (3, config.num_frames, 72, 96, 3), dtype=torch.uint8)
    out = model(frames, torch.randint(0, 500, (3, 16)), torch.zeros(3, 10, dtype=torch.long))
    assert out["logit"].shape == (3,)
    assert out["frame_logits"].shape == (3, config.num_frames + 1)


def test_batches_hold_equal_successes_and_failures():
    label = np.array([True] * 3 + [False] * 30)
    batches = BalancedBatches(label, 8, np.random.default_rng(0))
    for _ in range(20):
        index = next(batches)
        assert len(index) == 8 and label[index].sum() == 4
    with pytest.raises(ValueError, match="both classes"):
        BalancedBatches(np.ones(5, bool), 8, np.random.default_rng(0))


def test_shifted_instructions_swap_only_the_chosen_rows():
    ids = torch.arange(12).reshape(4, 3)
    out, matched = shifted_instructions(ids, torch.tensor([True, False, True, True]))
    assert torch.equal(out[1], ids[1]) and matched.tolist() == [0.0, 1.0, 0.0, 0.0]
    assert sorted(out[[0, 2, 3], 0].tolist()) == [0, 6, 9]  # a permutation of the chosen rows


def test_elm_loss_is_near_ln2_for_random_features():
    torch.manual_seed(0)
    model = EvalModel(preset("tiny"))
    data = synthetic_examples(16, 4, seed=1, separable=False)
    data.label[:] = True  # ELM is computed on the successes
    terms = losses(
        model,
        torch.from_numpy(data.frames),
        torch.from_numpy(data.instruction),
        torch.from_numpy(data.answer),
        torch.from_numpy(data.label.astype(np.float32)),
        torch.from_numpy(data.success_frame.astype(np.int64)),
        torch.Generator().manual_seed(0),
    )
    # Half matched, half shifted, and an untrained head near 0.5 for each: the loss is about ln 2.
    assert abs(float(terms["elm"].detach()) - math.log(2)) < 0.1


def test_a_tiny_run_learns_a_separable_set_and_round_trips(tmp_path):
    data, held = synthetic_examples(48, 4, seed=2), synthetic_examples(24, 4, seed=3)
    config = TrainEvalModelConfig(
        data=(), out=str(tmp_path / "m"), preset="tiny", steps=30, batch_size=8, lr=3e-3, seed=0, threads=1
    )
    summary = train(config, examples=data, progress=False)
    assert summary["train_episodes"] + summary["validation_episodes"] == 48
    result = score(tmp_path / "m", held)
    assert result["balanced_accuracy"] >= 0.9  # chance is 0.5
    model, threshold, _ = load(tmp_path / "m")
    from training.evaluation.trainer import prepare

    again = predict(model, prepare(held, model.config))
    assert np.array_equal(again, np.array(result["probability"], np.float32))  # saved weights reload exactly
    assert set(result["per_agent"]) == {"good", "bad"}
    # Continuing from the saved weights starts exactly there (lr 0 leaves them as they are).
    config = TrainEvalModelConfig(
        data=(),
        out=str(tmp_path / "m2"),
        preset="tiny",
        steps=1,
        batch_size=8,
        lr=0.0,
        threads=1,
        init_from=str(tmp_path / "m"),
    )
    train(config, examples=data, progress=False)
    assert np.array_equal(
        np.array(score(tmp_path / "m2", held)["probability"]), np.array(result["probability"])
    )


def test_examples_save_and_load_exactly(tmp_path):
    data = synthetic_examples(4, 4, seed=4)
    data.save(tmp_path / "x.npz")
    back = Examples.load(tmp_path / "x.npz")
    for key, value in vars(data).items():
        assert np.array_equal(vars(back)[key], value), key


def test_frame_selection_and_success_frame():
    steps = select_frames(10, 41, 32)
    assert steps[0] == 10 and steps[-1] == 41 and len(steps) == 32 and np.all(np.diff(steps) == 1)
    assert success_frame_index(np.array([0, 10, 20, 30]), 15) == 2
    assert success_frame_index(np.array([0, 10, 20, 30]), None) == 4


def test_metrics():
    assert balanced_accuracy([1, 1, 1, 0], [1, 1, 1, 1]) == 0.5  # always "success" is chance
    assert balanced_accuracy([1, 0], [1, 0]) == 1.0
    assert 0.2 < best_threshold([0, 0, 1, 1], [0.1, 0.2, 0.7, 0.9]) <= 0.7
    bins = reliability_bins([0, 1, 1], [0.05, 0.95, 0.91], bins=10)
    assert bins[0]["count"] == 1 and bins[9]["count"] == 2 and bins[9]["observed"] == 1.0
    r = r_squared([0.0, 0.5, 1.0], [0.1, 0.6, 1.1])
    assert r["trend_line"] == pytest.approx(1.0) and r["slope"] == pytest.approx(1.0)


def test_the_selection_score_weighs_the_human_analogue_half_and_each_agent_group_a_quarter():
    from training.evaluation.metrics import selection_score

    agents = ["scripted", "noisy-0.3", "wrong-object", "scripted", "random", "idle", "default", "default"]
    label = [1, 1, 0, 0, 0, 0, 1, 0]
    decided = [1, 1, 1, 0, 0, 1, 1, 1]  # human analogue 0.75, weak 0.5 (failures only), strong 0.5
    result = selection_score(label, decided, agents)
    assert result["groups"]["human_analogue"] == {"balanced_accuracy": 0.75, "episodes": 4}
    assert result["groups"]["weak_agent"]["balanced_accuracy"] == 0.5
    assert result["score"] == pytest.approx(0.5 * 0.75 + 0.25 * 0.5 + 0.25 * 0.5) and result["missing"] == []
    alone = selection_score(label[:4], decided[:4], agents[:4])
    assert alone["score"] == pytest.approx(0.75) and alone["missing"] == ["weak_agent", "strong_agent"]


def test_temporal_shift_moves_an_eighth_of_the_channels_each_way():
    from training.evaluation.modeling import TemporalShift

    x = torch.arange(2 * 3 * 16, dtype=torch.float32).reshape(6, 16, 1, 1)  # (B*F, C, 1, 1), B=2, F=3
    y = TemporalShift(3)(x).reshape(2, 3, 16)
    frames = x.reshape(2, 3, 16)
    assert torch.equal(y[:, 1:, :2], frames[:, :-1, :2]) and not y[:, 0, :2].any()  # from the previous frame
    assert torch.equal(y[:, :-1, 2:4], frames[:, 1:, 2:4]) and not y[:, -1, 2:4].any()  # from the next frame
    assert torch.equal(y[:, :, 4:], frames[:, :, 4:])
    model = EvalModel(preset("tiny", temporal_shift=True))
    out = model(
        torch.zeros(2, 4, 72, 96, 3, dtype=torch.uint8),
        torch.ones(2, 16, dtype=torch.long),
        torch.zeros(2, 10),
    )
    assert out["logit"].shape == (2,)


def test_a_spatial_grid_keeps_where_in_view_and_frames_reach_the_cnn_contiguous():
    config = preset("tiny", spatial_grid=(3, 4), frame_pool=1)
    assert EvalModelConfig.from_dict(config.to_dict()) == config
    assert EvalModelConfig.from_dict({k: v for k, v in config.to_dict().items() if k != "spatial_grid"}) == (
        preset("tiny", frame_pool=1)
    )  # models saved before the field existed load as a global average
    with pytest.raises(ValueError, match="spatial_grid"):
        preset("tiny", spatial_grid=(0, 4))
    model = EvalModel(config)
    seen = []
    model.vision.register_forward_pre_hook(lambda module, args: seen.append(args[0]))
    frames = torch.zeros(2, config.num_frames, 72, 96, 3, dtype=torch.uint8)
    frames[0, :, :36, :48] = 255  # a bright top-left quarter: same mean colour as the bottom-right below
    frames[1, :, 36:, 48:] = 255
    video = model.encode_frames(frames)
    # Channels-last input with a contiguous gradient crashed torch's adaptive-pool backward (see encode_frames).
    assert seen[0].is_contiguous()
    assert not torch.allclose(video[0], video[1])
    video.sum().backward()


def test_cli_set_parses_json_overrides_and_names_bad_fields():
    from training.evaluation.cli import _overrides

    assert _overrides(["spatial_grid=[3, 4]", "num_frames=32"]) == {"spatial_grid": (3, 4), "num_frames": 32}
    with pytest.raises(ValueError, match="FIELD one of"):
        _overrides(["colour=3"])
    with pytest.raises(ValueError, match="not JSON"):
        _overrides(["num_frames=three"])


def test_agent_vision_copies_the_agents_resnet_keeps_it_frozen_and_saves_it(tmp_path):
    from training.agent.configuration import make_config
    from training.agent.modeling import Agent
    from training.agent.policy import save_agent

    torch.manual_seed(5)
    agent = Agent(make_config("tiny"))
    save_agent(agent, tmp_path / "agent")
    with pytest.raises(ValueError, match="agent_vision"):
        preset("tiny", vision="agent", frame_pool=1)  # no AgentConfig
    with pytest.raises(ValueError, match="frame_pool"):
        preset("tiny", vision="agent", agent_vision=agent.config.to_dict(), frame_pool=2)
    data, held = synthetic_examples(32, 4, seed=2), synthetic_examples(16, 4, seed=3)
    config = TrainEvalModelConfig(
        data=(), out=str(tmp_path / "m"), preset="tiny", steps=5, batch_size=8, lr=3e-3, threads=1,
        agent_vision_from=str(tmp_path / "agent"),
    )  # fmt: skip
    train(config, examples=data, progress=False)
    model, _, meta = load(tmp_path / "m")  # self-contained: the agent's weights travel with the model
    assert meta["config"]["vision"] == "agent" and meta["config"]["frame_pool"] == 1
    for name, value in agent.resnet.state_dict().items():
        assert torch.equal(model.vision.resnet.state_dict()[name], value), name  # copied, and never trained
    assert not any(p.requires_grad for p in model.vision.resnet.parameters())
    torch.manual_seed(config.seed)
    initial = EvalModel(model.config).vision.project.weight  # the trainer's initial projection
    assert not torch.equal(model.vision.project.weight, initial)  # the projection of the tokens is trained
    result = score(tmp_path / "m", held)  # from the frames, through the frozen ResNet
    assert len(result["probability"]) == 16
    from training.evaluation.trainer import frozen_features, prepare

    cached = predict(model, frozen_features(model, prepare(held, model.config)))  # as the trainer does
    np.testing.assert_allclose(cached, result["probability"], rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="frozen_features"):
        EvalModel(preset("tiny")).frozen_features(torch.zeros(1, 4, 72, 96, 3, dtype=torch.uint8))


def test_instruction_attention_reads_each_frame_with_the_instruction():
    from training.agent.configuration import make_config
    from training.agent.modeling import Agent
    from training.evaluation.trainer import frozen_features, prepare

    torch.manual_seed(6)
    agent = Agent(make_config("tiny"))
    with pytest.raises(ValueError, match="instruction_attention"):
        preset("tiny", instruction_attention=True)  # needs the agent's visual tokens
    config = preset("tiny", vision="agent", agent_vision=agent.config.to_dict(), frame_pool=1)
    attending = EvalModel(replace(config, instruction_attention=True)).eval()
    frames = torch.randint(0, 256, (2, config.num_frames, 72, 96, 3), dtype=torch.uint8)
    video = attending.encode_frames(frames)
    tokens = agent.config.visual_tokens
    assert video.shape == (2, config.num_frames, 1 + tokens, config.d_model)
    a, b = torch.tensor([[5, 6, 0, 0] + [0] * 12] * 2), torch.tensor([[7, 8, 9, 0] + [0] * 12] * 2)
    answer = torch.zeros(2, config.answer_tokens, dtype=torch.long)
    words = attending.instruction_embedding(a)[:, :2].mean(1)
    read = attending.vision.read_out(video, words)
    assert read.shape == (2, config.num_frames, config.d_model)
    assert not torch.allclose(
        read, attending.vision.read_out(video, attending.instruction_embedding(b)[:, :3].mean(1))
    )
    assert attending.pooled(video, a, answer).shape == (2, config.d_model * (1 + config.dummy_tokens))
    # the cached features give what the frames give, as for the plain agent vision
    held = synthetic_examples(4, config.num_frames, seed=1)
    held = prepare(held, attending.config)
    cached = predict(attending, frozen_features(attending, held))
    direct = predict(attending, held)
    np.testing.assert_allclose(cached, direct, rtol=1e-5, atol=1e-6)


def test_an_ensemble_averages_its_members_and_round_trips(tmp_path):
    from training.evaluation.modeling import EvalEnsemble
    from training.evaluation.trainer import prepare

    data, held = synthetic_examples(48, 4, seed=2), synthetic_examples(24, 4, seed=3)
    values = dict(data=(), preset="tiny", steps=20, batch_size=8, lr=3e-3, seed=0, threads=1)
    single = train(TrainEvalModelConfig(out=str(tmp_path / "one"), **values), examples=data, progress=False)
    summary = train(
        TrainEvalModelConfig(out=str(tmp_path / "ens"), ensemble=3, **values), examples=data, progress=False
    )
    assert summary["members"] == 3 and len(summary["member_validation_balanced_accuracy"]) == 3
    assert {row["member"] for row in summary["history"]} == {0, 1, 2}
    ensemble, threshold, meta = load(tmp_path / "ens")
    assert isinstance(ensemble, EvalEnsemble) and meta["members"] == 3 and threshold == summary["threshold"]
    one, _, _ = load(tmp_path / "one")
    for name, value in one.state_dict().items():  # member 0 is the single model of the same seed
        assert torch.equal(ensemble.members[0].state_dict()[name], value), name
    assert not torch.equal(ensemble.members[1].success_head[-1].weight, one.success_head[-1].weight)
    examples = prepare(held, ensemble.config)
    members = np.stack([predict(m, examples) for m in ensemble.members])
    mean = predict(ensemble, examples)
    np.testing.assert_allclose(mean, members.mean(0), rtol=1e-5, atol=1e-6)
    result = score(tmp_path / "ens", held)
    assert np.array_equal(np.array(result["probability"], np.float32), mean)  # reloads exactly
    # each member is also scored alone, with the threshold it would have had alone: member 0 is the single run
    alone = score(tmp_path / "one", held)
    assert [m["member"] for m in result["members"]] == [0, 1, 2]
    assert result["members"][0]["threshold"] == alone["threshold"] == summary["member_thresholds"][0]
    assert result["members"][0]["balanced_accuracy"] == alone["balanced_accuracy"]
    assert "members" not in alone
    assert single["validation_episodes"] == summary["validation_episodes"]
    with pytest.raises(ValueError, match="ensemble: 0; need at least 1"):
        TrainEvalModelConfig(data=(), out="x", ensemble=0)
    with pytest.raises(ValueError, match="ensemble"):
        train(
            TrainEvalModelConfig(out=str(tmp_path / "m3"), init_from=str(tmp_path / "ens"), **values),
            examples=data,
            progress=False,
        )


def test_an_agent_vision_ensemble_encodes_frames_once_and_scores_from_frames(tmp_path):
    from training.agent.configuration import make_config
    from training.agent.modeling import Agent
    from training.agent.policy import save_agent
    from training.evaluation.trainer import frozen_features, prepare

    torch.manual_seed(5)
    save_agent(Agent(make_config("tiny")), tmp_path / "agent")
    data, held = synthetic_examples(32, 4, seed=2), synthetic_examples(16, 4, seed=3)
    config = TrainEvalModelConfig(
        data=(), out=str(tmp_path / "m"), preset="tiny", steps=5, batch_size=8, lr=3e-3, threads=1,
        agent_vision_from=str(tmp_path / "agent"), ensemble=2,
    )  # fmt: skip
    train(config, examples=data, progress=False)
    ensemble, _, _ = load(tmp_path / "m")
    result = score(tmp_path / "m", held)  # uint8 frames: the shared frozen ResNet runs once per batch
    cached = frozen_features(ensemble.members[0], prepare(held, ensemble.config))
    members = np.stack([predict(m, cached) for m in ensemble.members])
    np.testing.assert_allclose(members.mean(0), result["probability"], rtol=1e-5, atol=1e-6)
