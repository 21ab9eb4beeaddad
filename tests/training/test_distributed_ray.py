"""Interactive GAIL training on a real local 2-CPU Ray: a short job changes both models' parameters, writes
checkpoints for each learner, and resumes from the run directory; `playroom train` dispatches on `kind`."""

from __future__ import annotations

import json
from argparse import Namespace

import pytest
import torch

from training.agent.configuration import make_config
from training.agent.modeling import Agent
from training.agent.policy import Policy, load_agent
from training.generate import GenerateConfig, generate, session_of
from training.rl.cli import is_gail
from training.rl.config import GailTrainConfig
from training.rl.discriminator import RewardModel


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    root = tmp_path_factory.mktemp("ray_demos")
    generate(
        GenerateConfig(out=str(root), episodes=2, seed=0, prompts=("lift",), max_seconds=10), progress=False
    )
    return root / session_of(0)


def _config(session, out, **overrides):
    values = dict(
        data=(str(session),), out=str(out), preset="tiny", discriminator="tiny", steps=2, batch_size=2,
        unroll=6, episode_steps=10, online_actors=2, setter_replay=0.5, checkpoint_every=1, log_every=1,
        actor_cpus=0.25, seed=3,
    )  # fmt: skip
    return GailTrainConfig(**{**values, **overrides})


def test_playroom_train_dispatches_on_kind(tmp_path):
    gail = tmp_path / "g.yaml"
    gail.write_text("kind: gail\ndata: [x]\nout: y\n")
    bc = tmp_path / "b.yaml"
    bc.write_text("data: [x]\nout: y\n")
    assert is_gail(Namespace(config=str(gail), resume=None))
    assert not is_gail(Namespace(config=str(bc), resume=None))
    bad = tmp_path / "k.yaml"
    bad.write_text("kind: ppo\n")
    with pytest.raises(ValueError, match="kind 'ppo'"):
        is_gail(Namespace(config=str(bad), resume=None))


@pytest.mark.slow
def test_a_short_ray_job_trains_checkpoints_and_resumes(session, tmp_path):
    from training.rl.distributed import _bf16, resume_gail, train_gail

    run = tmp_path / "run"
    config = _config(session, run)
    result = train_gail(config)
    assert [line["step"] for line in result["agent"]] == [1, 2]
    assert [line["step"] for line in result["reward_model"]] == [1, 2]
    assert result["env_steps"] >= 2 * 2 * 6 and "rl/policy_gradient" in result["agent"][-1]
    assert is_gail(Namespace(config=None, resume=str(run)))

    torch.manual_seed(config.seed)
    initial = Agent(make_config("tiny", "B.A"))
    trained, _ = load_agent(run / "agent" / "checkpoints" / "step_00000002")
    assert any(
        not torch.equal(a, b)
        for a, b in zip(initial.state_dict().values(), trained.state_dict().values(), strict=True)
    )
    Policy.load(run / "agent" / "checkpoints" / "step_00000002")  # a playable policy checkpoint
    RewardModel.load(run / "reward_model" / "checkpoints" / "step_00000002")
    with pytest.raises(FileExistsError, match="resume"):
        train_gail(config)

    resumed = resume_gail(run, steps=3)
    assert [line["step"] for line in resumed["agent"]] == [3]
    assert (run / "agent" / "checkpoints" / "last").read_text() == "step_00000003"
    trainer = json.loads(
        (run / "reward_model" / "checkpoints" / "step_00000003" / "trainer.json").read_text()
    )
    assert trainer["step"] == 3
    # the precision recorded is the one the learners computed in (it was always "fp32" before)
    assert trainer["precision"] == ("bf16" if _bf16(config) else "fp32")
    lines = (run / "agent" / "metrics.jsonl").read_text().splitlines()
    assert [json.loads(line)["step"] for line in lines] == [1, 2, 3]
    for name in ("agent", "reward_model"):  # the seconds trained go on across the resume
        before, after = (
            json.loads((run / name / "checkpoints" / f"step_{s:08d}" / "trainer.json").read_text())
            for s in (2, 3)
        )
        assert after["train_seconds"] > before["train_seconds"] > 0


def test_resuming_a_gail_run_whose_time_budget_is_spent_is_refused(session, tmp_path):
    from training.rl.distributed import TRAIN_CONFIG, resume_gail

    run = tmp_path / "run"
    config = _config(session, run, time_budget_s=60)
    run.mkdir()
    (run / TRAIN_CONFIG).write_text(json.dumps(config.to_dict()))
    for name, seconds in (("agent", 58.0), ("reward_model", 61.5)):
        checkpoint = run / name / "checkpoints" / "step_00000040"
        checkpoint.mkdir(parents=True)
        (checkpoint / "trainer.json").write_text(json.dumps({"step": 40, "train_seconds": seconds}))
        (run / name / "checkpoints" / "last").write_text(checkpoint.name)
    with pytest.raises(ValueError, match=r"reward_model: time_budget_s 60 s is spent \(61.5 s trained"):
        resume_gail(run)
    with pytest.raises(ValueError, match=r"agent: time_budget_s 55 s is spent \(58.0 s trained"):
        resume_gail(run, time_budget_s=55)  # --time-budget overrides the saved config's


def test_gail_without_bc_trains_both_learners(session, tmp_path):
    # G·A: no BC batch. The dataset actor used to fill the bc queue nobody takes and then wait on it, so
    # the reward learner stopped after its first demonstration batch (queue_size 1), its full online queue
    # stopped the actors, and the agent learner, 2 unrolls a step, starved before step 4: the job hung.
    from training.rl.distributed import train_gail

    # Its actors also play 2 rooms each (actor_envs): every round leaves a second unroll waiting on the full
    # queue, and the job still finishes.
    config = _config(
        session, tmp_path / "run", bc=False, setter_replay=0.0, variant="B", queue_size=1, steps=4,
        actor_envs=2,
    )  # fmt: skip
    result = train_gail(config)
    assert [line["step"] for line in result["agent"]] == [1, 2, 3, 4]
    assert [line["step"] for line in result["reward_model"]] == [1, 2, 3, 4]
    assert not any(k.startswith("bc/") for k in result["agent"][-1])


def test_the_agent_learner_starts_from_init_from_and_resume_overrides_it(session, tmp_path):
    from training.agent.policy import save_agent
    from training.rl.distributed import AgentLearner

    torch.manual_seed(4)
    source = Agent(make_config("tiny", "B.A"))
    save_agent(source, tmp_path / "bc")
    learner = AgentLearner(_config(session, tmp_path / "run", init_from=str(tmp_path / "bc")), resume=False)
    for name, value in source.state_dict().items():
        assert torch.equal(learner.module.state_dict()[name], value), name
    with torch.no_grad():
        for p in learner.module.parameters():
            p.add_(1.0)  # stands in for training
    learner._save(12.5)  # as if after 12.5 s of training
    resumed = AgentLearner(_config(session, tmp_path / "run", init_from=str(tmp_path / "bc")), resume=True)
    for name, value in learner.module.state_dict().items():
        assert torch.equal(resumed.module.state_dict()[name], value), name  # the run's own checkpoint wins
    assert resumed.start_step() == 0 and resumed.trained_s == 12.5  # its clock goes on from there


def test_actors_that_cannot_all_fit_rays_cpus_are_an_error_not_a_hang(session, tmp_path):
    from training.rl.distributed import _check_cpus

    config = _config(session, tmp_path / "run", actor_cpus=0.5, probe_every=10)  # 6 actors x 0.5 = 3 CPUs
    with pytest.raises(
        ValueError, match=r"actor_cpus: 0.5 x 6 actors .* = 3 CPUs, but Ray has 2; set actor_cpus <= 0.33"
    ):
        _check_cpus(config, 2.0)
    _check_cpus(_config(session, tmp_path / "run", actor_cpus=0.25, probe_every=10), 2.0)
    assert GailTrainConfig(data=("x",), out="y").actor_cpus * 5 <= 2  # the defaults fit a 2-CPU local Ray


def test_a_stalled_or_failed_job_is_an_error_not_a_hang():
    import time

    import ray
    from ray.util.queue import Queue

    from training.rl.distributed import ParameterServer, _await_learners

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:

        @ray.remote(num_cpus=0)
        def blocked(seconds):
            time.sleep(seconds)
            return []

        @ray.remote(num_cpus=0)
        def crashes():
            raise ValueError("the online actor's room failed to compile")

        server = ray.remote(ParameterServer).options(num_cpus=0).remote()
        ray.get(server.push.remote("agent", 3, [None]))
        queues = {"agent": Queue(maxsize=2, actor_options={"num_cpus": 0})}
        learners = [blocked.remote(600), blocked.remote(600)]
        with pytest.raises(
            RuntimeError, match=r"no learner step in 1 s .*'agent': 3.*queue fill \{'agent': 0\}"
        ):
            _await_learners(learners, [], server, queues, stall_timeout_s=1.0, poll_s=0.1)
        with pytest.raises(Exception, match="room failed to compile"):
            _await_learners(learners, [crashes.remote()], server, queues, stall_timeout_s=0.0, poll_s=0.1)
        done = [blocked.remote(0), blocked.remote(0)]
        assert _await_learners(done, [blocked.remote(600)], server, queues, 1.0, poll_s=0.1) == [[], []]
    finally:
        ray.shutdown()


def test_a_reward_model_start_that_does_not_fit_is_refused_before_ray_starts(session, tmp_path):
    from training.rl.distributed import train_gail

    run = tmp_path / "run"
    with pytest.raises(FileNotFoundError, match="reward_init_from"):
        train_gail(_config(session, run, reward_init_from=str(tmp_path / "nowhere")))
    with pytest.raises(ValueError, match="reward_init_from: .*mmt_mlp"):  # small agent, tiny reward model
        train_gail(_config(session, run, reward_init_from="training/policies/default"))
    assert not run.exists()


def test_a_generate_output_directory_stands_for_its_sessions(session, tmp_path):
    # As in BC configs: `data: [runs/demos_w]` reads every session `playroom generate` wrote there.
    from training.rl.distributed import DatasetActor

    whole = DatasetActor(_config(session.parent, tmp_path / "a"), seed=0)
    one = DatasetActor(_config(session, tmp_path / "b"), seed=0)
    assert len(whole.solver) == len(one.solver) > 0
