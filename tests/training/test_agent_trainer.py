"""BC trainer: a smoke run on a tiny generated dataset, and resume that continues bit-identically."""

from __future__ import annotations

import json

import pytest
import torch

from recordings.reader import SessionReader
from recordings.unroll import UnrollConfig
from training.agent.data import UnrollDataset
from training.agent.policy import Policy, load_agent
from training.agent.trainer import TrainConfig, train
from training.generate import GenerateConfig, generate, session_of


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    root = tmp_path_factory.mktemp("demos")
    generate(GenerateConfig(out=str(root), episodes=2, seed=0, prompts=("lift",)), progress=False)
    return root / session_of(0)


def _config(session, out, **overrides):
    values = dict(
        data=(str(session),), out=str(out), preset="tiny", steps=4, batch_size=3, unroll=8,
        lr=1e-3, checkpoint_every=2, log_every=1, seed=7,
    )  # fmt: skip
    return TrainConfig(**{**values, **overrides})


def test_dataset_inputs_follow_the_policy_rules(session):
    dataset = UnrollDataset(list(SessionReader(session)), UnrollConfig(length=8, role="solver"))
    heard = torch.stack([item["other"] for item in dataset.items])  # (N, T, 16)
    assert (heard != 0).any(), "the solver heard the setter's instruction"
    assert all((item["prompt"] == 0).all() for item in dataset.items)  # solver: no prompt
    item = dataset.items[0]
    assert item["first"][0] and (item["step_features"][0] == 0).all()
    assert dataset.candidates.shape[1] == 2 and len(dataset.candidates) > 0


def test_smoke_run_writes_metrics_and_a_policy_checkpoint(session, tmp_path):
    lines = train(_config(session, tmp_path / "run"))
    assert [line["step"] for line in lines] == [1, 2, 3, 4]
    for key in ("total", "bc/motor", "bc/language", "lm", "ov", "bc/look", "bc/word"):
        assert key in lines[0] and lines[0][key] == lines[0][key]  # present and not NaN
    run = tmp_path / "run"
    assert (run / "checkpoints" / "last").read_text() == "step_00000004"
    assert sorted(p.name for p in (run / "checkpoints").glob("step_*")) == ["step_00000002", "step_00000004"]
    policy = Policy.load(run / "checkpoints" / "step_00000004")
    assert policy.config.vision_input and policy.checkpoint_sha256
    with pytest.raises(FileExistsError, match="resume"):
        train(_config(session, run))


def test_resume_continues_bit_identically(session, tmp_path):
    train(_config(session, tmp_path / "straight"))
    train(_config(session, tmp_path / "split", steps=2))
    train(_config(session, tmp_path / "split"), resume=True)
    a, _ = load_agent(tmp_path / "straight" / "checkpoints" / "step_00000004")
    b, _ = load_agent(tmp_path / "split" / "checkpoints" / "step_00000004")
    for (name, x), (_, y) in zip(a.state_dict().items(), b.state_dict().items(), strict=True):
        torch.testing.assert_close(y, x, rtol=0, atol=0, msg=name)
    straight = (tmp_path / "straight" / "metrics.jsonl").read_text().splitlines()
    split = (tmp_path / "split" / "metrics.jsonl").read_text().splitlines()
    drop_wall = [{k: v for k, v in json.loads(ln).items() if k != "wall_s"} for ln in straight + split]
    assert drop_wall[:4] == drop_wall[4:]


def test_bad_train_configs_say_how_to_fix(session, tmp_path):
    with pytest.raises(ValueError, match="TrainConfig.batch_size"):
        _config(session, tmp_path, batch_size=0)
    with pytest.raises(ValueError, match="variant"):
        _config(session, tmp_path, variant="BGR")
    with pytest.raises(ValueError, match="TrainConfig.data"):
        _config(session, tmp_path, data=())


def test_resume_from_the_run_directory_alone(session, tmp_path):
    from training.agent.trainer import resume_run

    train(_config(session, tmp_path / "run", steps=2))
    lines = resume_run(tmp_path / "run", steps=3)
    assert [line["step"] for line in lines] == [3]


def test_the_time_budget_counts_the_seconds_before_a_resume(session, tmp_path):
    from training.agent.trainer import main, resume_run

    run = tmp_path / "run"
    train(_config(session, run, steps=2))
    trained = json.loads((run / "checkpoints" / "step_00000002" / "trainer.json").read_text())[
        "train_seconds"
    ]
    assert trained > 0
    # A budget the checkpoint has spent is refused by name, before a step and with the run untouched.
    with pytest.raises(ValueError, match="time_budget_s .* is spent"):
        resume_run(run, steps=4, time_budget_s=trained / 2)
    with pytest.raises(ValueError, match="--time-budget"):
        main(["--resume", str(run), "--time-budget", str(trained / 2)])
    assert (run / "checkpoints" / "last").read_text() == "step_00000002"
    # The clock goes on from the checkpoint's seconds: a budget a hair above them allows exactly one step
    # (a fresh clock would allow about as many steps as the first two took).
    lines = resume_run(run, steps=10, time_budget_s=trained + 1e-6)
    assert [line["step"] for line in lines] == [3] and lines[0]["wall_s"] > trained
    later = json.loads((run / "checkpoints" / "step_00000003" / "trainer.json").read_text())
    assert later["train_seconds"] > trained


def test_repository_train_preset_parses():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    config = TrainConfig.from_yaml(root / "configs" / "train" / "small_ba.yaml")
    assert (config.preset, config.variant, config.unroll, config.lr, config.beta1) == (
        "small",
        "B.A",
        50,
        1e-4,
        0.0,
    )


def test_periodic_evaluation_never_moves_the_training(session, tmp_path):
    train(_config(session, tmp_path / "plain", timeline=False))
    lines = train(
        _config(session, tmp_path / "evaluated", eval_every=2, validation_data=(str(session),), timeline=True)
    )
    assert [("val/total" in line, "val/bc/move" in line) for line in lines] == [
        (False, False),
        (True, True),
    ] * 2
    assert lines[1]["val/total"] == lines[1]["val/total"]  # not NaN
    a, _ = load_agent(tmp_path / "plain" / "checkpoints" / "step_00000004")
    b, _ = load_agent(tmp_path / "evaluated" / "checkpoints" / "step_00000004")
    for (name, x), (_, y) in zip(a.state_dict().items(), b.state_dict().items(), strict=True):
        torch.testing.assert_close(y, x, rtol=0, atol=0, msg=name)
    timeline = tmp_path / "evaluated" / "timeline" / "from_step_00000000.rrd"
    assert timeline.is_file() and timeline.stat().st_size > 0


def test_validation_losses_are_a_function_of_the_weights(session):
    from training.agent.modeling import Agent
    from training.agent.periodic_eval import validation_losses

    config = _config(session, "unused")
    torch.manual_seed(0)
    agent = Agent(config.agent_config())
    dataset = UnrollDataset(list(SessionReader(session)), UnrollConfig(length=8, role="solver"))
    first, second = validation_losses(agent, dataset, 4), validation_losses(agent, dataset, 4)
    assert first == second and agent.training
    assert abs(first["val/lm"] - 0.6931) < 0.05  # untrained: language matching at chance


@pytest.mark.slow
def test_periodic_probe_run(session, tmp_path):
    solver = train(
        _config(session, tmp_path / "solver", steps=1, eval_every=1, eval_probe_episodes=1,
                eval_probe_kinds=("existence",))
    )  # fmt: skip
    assert solver[-1]["probe/existence"] in (0.0, 1.0) and solver[-1]["probe/mean"] in (0.0, 1.0)


def test_periodic_setter_metrics_beside_the_recorded_setter(session, tmp_path):
    setter = train(
        _config(session, tmp_path / "setter", steps=1, role="setter", eval_every=1,
                validation_data=(str(session),), eval_setter_episodes=1, eval_setter_steps=20)
    )  # fmt: skip
    line = setter[-1]
    assert line["setter/recorded/mean_utterances_per_episode"] >= 1.0  # the scripted setter spoke
    assert "setter/agent/mean_utterances_per_episode" in line and "val/bc/word" in line


def test_memory_mapped_frames_give_the_same_items_and_training(session, tmp_path):
    episodes, config = list(SessionReader(session)), UnrollConfig(length=8, role="solver")
    in_memory = UnrollDataset(episodes, config)
    mapped = UnrollDataset(episodes, config, frames_file=tmp_path / "frames.u8")
    assert len(mapped) == len(in_memory) and mapped.frames is not None
    assert "rgb" not in mapped.items[0]  # the frames live in the file, not in process memory
    for i in range(len(in_memory)):
        a, b = in_memory[i], mapped[i]
        assert a.keys() == b.keys()
        for key in a:
            torch.testing.assert_close(b[key], a[key], rtol=0, atol=0, msg=key)
    train(_config(session, tmp_path / "memory", steps=2, timeline=False))
    train(_config(session, tmp_path / "disk", steps=2, timeline=False, frames_on_disk=True))
    assert (tmp_path / "disk" / "cache" / "frames.u8").is_file()
    x, _ = load_agent(tmp_path / "memory" / "checkpoints" / "step_00000002")
    y, _ = load_agent(tmp_path / "disk" / "checkpoints" / "step_00000002")
    for (name, p), (_, q) in zip(x.state_dict().items(), y.state_dict().items(), strict=True):
        torch.testing.assert_close(q, p, rtol=0, atol=0, msg=name)


def test_milestone_checkpoints_outlive_rotation(session, tmp_path):
    run = tmp_path / "run"
    train(_config(session, run, steps=6, checkpoint_every=1, keep_checkpoints=2, keep_every=3))
    names = sorted(p.name for p in (run / "checkpoints").glob("step_*"))
    assert names == ["step_00000003", "step_00000005", "step_00000006"]  # milestone 3 + the newest two
    with pytest.raises(ValueError, match="TrainConfig.keep_every"):
        _config(session, tmp_path, keep_every=-1)


def test_init_from_starts_the_run_from_a_checkpoints_weights(session, tmp_path):
    from training.agent.configuration import make_config
    from training.agent.modeling import Agent
    from training.agent.policy import init_weights, save_agent

    torch.manual_seed(11)
    source = Agent(make_config("tiny", "B.A"))
    save_agent(source, tmp_path / "source")
    # lr 1e-12: one Adam step moves no weight by more than ~1e-12, so the run's weights are the source's
    train(_config(session, tmp_path / "run", steps=1, lr=1e-12, init_from=str(tmp_path / "source")))
    tuned, _ = load_agent(tmp_path / "run" / "checkpoints" / "step_00000001")
    train(_config(session, tmp_path / "scratch", steps=1, lr=1e-12))
    scratch, _ = load_agent(tmp_path / "scratch" / "checkpoints" / "step_00000001")
    for name, value in source.state_dict().items():
        torch.testing.assert_close(tuned.state_dict()[name], value, rtol=0, atol=1e-9, msg=name)
    assert not all(torch.equal(scratch.state_dict()[k], v) for k, v in source.state_dict().items())
    with pytest.raises(ValueError, match="vision_input"):  # B(no vis.) cannot start from a B·A checkpoint
        init_weights(Agent(make_config("tiny", "B-no-vis")), tmp_path / "source")
    plain = Agent(make_config("tiny", "B"))  # only loss weights differ: a B run may start from B·A
    init_weights(plain, tmp_path / "source")
    for name, value in source.state_dict().items():
        assert torch.equal(plain.state_dict()[name], value), name
    assert plain.config.ov_weight == 0.0 and plain.config.lm_weight == 0.0


def test_a_time_budget_stops_at_a_step_boundary_with_a_checkpoint(session, tmp_path):
    lines = train(_config(session, tmp_path / "run", steps=50, time_budget_s=1e-9))
    assert [line["step"] for line in lines] == [1]  # the first step already ends the budget
    assert (tmp_path / "run" / "checkpoints" / "last").read_text() == "step_00000001"
    with pytest.raises(ValueError, match="time_budget_s"):
        _config(session, tmp_path / "bad", time_budget_s=-1.0)


def test_a_generate_directory_stands_for_its_sessions(session, tmp_path):
    from training.agent.trainer import session_dirs

    root = session.parent
    assert session_dirs((str(root),)) == [session]
    assert session_dirs((str(session),)) == [session]
    assert session_dirs((str(tmp_path / "missing"),)) == [tmp_path / "missing"]  # SessionReader names it


def test_the_device_is_checked_and_auto_picks_what_is_there(session, tmp_path):
    from training.agent.trainer import resolve_device

    with pytest.raises(ValueError, match="TrainConfig.device"):
        _config(session, tmp_path, device="tpu")
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    assert resolve_device("auto").type == expected
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="no CUDA"):
            resolve_device("cuda")


def test_precision_is_checked_recorded_and_bf16_computes_the_same_losses(session, tmp_path):
    from training.agent.trainer import native_bf16, resolve_precision

    with pytest.raises(ValueError, match="TrainConfig.precision.*allowed: auto, fp32, bf16"):
        _config(session, tmp_path, precision="fp16")
    cpu = torch.device("cpu")
    assert resolve_precision("fp32", cpu) is None and resolve_precision("bf16", cpu) is torch.bfloat16
    assert resolve_precision("auto", cpu) is (torch.bfloat16 if native_bf16(cpu) else None)
    lines = {}
    for name in ("fp32", "bf16"):
        run = tmp_path / name
        lines[name] = train(_config(session, run, precision=name, steps=2))
        trainer = json.loads((run / "checkpoints" / "step_00000002" / "trainer.json").read_text())
        assert trainer["precision"] == name
    # Step 1 scores the same weights on the same batch: bf16 rounds, it does not change the loss.
    first32, first16 = lines["fp32"][0], lines["bf16"][0]
    for key in ("total", "bc/motor", "bc/language", "lm", "ov"):
        assert first16[key] == pytest.approx(first32[key], rel=0.02), key
