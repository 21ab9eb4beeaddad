"""Interactive GAIL training on Ray: actors, two learners, parameters through the object store, resume.

Paper, appendix "Distributed Training Infrastructure", at the scale of one machine (or a cluster with
`ray_address`):

    DatasetActor      demonstration unrolls -> BC batches (setter and solver, half each) -> bc queue
                                            -> solver batches, no-ops kept (positives)  -> demo queue
                      (both strided by `action_repeat`, as the agent acts, with the steps before each
                      positive unroll for the discriminator's buffer)
    OnlineActor x N   interactive or setter-replay episodes, rewards from the current reward model
                                            -> solver unrolls -> agent queue and reward queue
    AgentLearner      B BC unrolls + B online unrolls per step (2 x B), BC + V-trace (+ DAgger)
    RewardLearner     B demonstration unrolls + B online unrolls per step, L_LM + 0.01 L_GAIL
    ProbeActor        every `probe_every` agent versions, the six scripted probe tasks (logged)

Learners `ray.put` their parameters after every step and hand the reference to the `ParameterServer`;
actors fetch the newest at the start of each unroll (the paper's "sync parameters at the start of each
unroll"). Queues are `ray.util.queue.Queue(maxsize=queue_size)`: an actor whose queue is full waits, so
producers never outrun the learners; a learner that has finished closes its queue, so actors stop waiting
on it. Every actor runs with OMP_NUM_THREADS=1 and one torch thread.

Checkpoints: each learner writes its own, atomically, as the BC trainer does
(`training.agent.trainer.save_checkpoint`): `RUN/agent/checkpoints/step_N/` (a `Policy` checkpoint:
`--solver DIR` plays it, at its `action_repeat`, which `acting.json` records beside the weights
(`training.rl.action_repeat`); plus optimizer and trainer.json) and `RUN/reward_model/checkpoints/step_N/` (a
`RewardModel` directory). `--resume` reloads both learners' weights, optimizers, step counters and seconds
trained (`time_budget_s` counts across resumes); the actors' episodes restart (asynchronous collection is
not bit-identical, unlike BC).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from training.rl.config import GailTrainConfig

ACTOR_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "LP_NUM_THREADS": "1"}
"""Environment of every actor process: one BLAS thread, one llvmpipe thread."""
TRAIN_CONFIG = "gail_config.json"
STARTUP_TIMEOUT_S = 600.0
"""How long actors may take to start (processes, imports, datasets in memory) before the run fails."""


def _single_thread() -> None:
    import torch

    torch.set_num_threads(1)


def _numpy_state(module) -> dict[str, np.ndarray]:
    return {k: v.detach().cpu().numpy().copy() for k, v in module.state_dict().items()}


def _torch_state(state: dict[str, np.ndarray]):
    import torch

    return {k: torch.from_numpy(np.asarray(v)) for k, v in state.items()}


def _deliver(item, queues: dict, server) -> None:
    """Puts `item` into every open queue, waiting while one is full (backpressure); gives up on stop."""
    import ray
    from ray.util.queue import Full

    pending = dict(queues)
    while pending:
        stop, closed = ray.get(server.status.remote())
        if stop:
            return
        for name in list(pending):
            if name in closed:
                del pending[name]
                continue
            try:
                pending[name].put_nowait(item)
                del pending[name]
            except Full:
                pass
        if pending:
            time.sleep(0.05)


class ParameterServer:
    """Holds the newest parameter references and the run's stop and closed-queue flags."""

    def __init__(self) -> None:
        self.refs: dict[str, list] = {}
        self.versions: dict[str, int] = {}
        self.stop = False
        self.closed: set[str] = set()

    def push(self, name: str, version: int, ref: list) -> None:
        """Records parameters `ref` (a one-element list, so the reference is not resolved) as `name`."""
        self.refs[name], self.versions[name] = ref, version

    def latest(self, name: str) -> tuple[int, list | None]:
        return self.versions.get(name, -1), self.refs.get(name)

    def status(self) -> tuple[bool, set[str]]:
        return self.stop, self.closed

    def steps(self) -> dict[str, int]:
        """Each learner's newest pushed step (its progress, for the driver's stall watchdog)."""
        return dict(self.versions)

    def close(self, queue: str) -> None:
        self.closed.add(queue)

    def request_stop(self) -> None:
        self.stop = True


class DatasetActor:
    """Cuts demonstration unrolls into BC batches and reward-model positive batches."""

    def __init__(self, config: GailTrainConfig, seed: int) -> None:
        _single_thread()
        from recordings.reader import SessionReader
        from recordings.unroll import UnrollConfig
        from training.agent.data import UnrollDataset
        from training.agent.trainer import session_dirs

        self.config, self.seed = config, seed
        text = config.agent.get("text_tokens", 16)
        episodes = [e for d in session_dirs(config.data) for e in SessionReader(d)]
        # Strided as the agent acts (appendix "GAIL Data Processing": "we strided the data and used every
        # other observation and original action"), BC and the reward model's positives alike.
        stride = {"stride": config.action_repeat, "stride_mode": config.stride_mode}
        self.solver = UnrollDataset(
            episodes, UnrollConfig(length=config.unroll, role="solver", **stride), text
        )
        self.setter = UnrollDataset(
            episodes, UnrollConfig(length=config.unroll, role="setter", **stride), text
        )
        # The reward model's positives keep every step, as the agent's online unrolls do: with no-op runs
        # condensed (BC's preprocessing) the discriminator could tell them apart by their pace alone.
        full = UnrollConfig(length=config.unroll, role="solver", condense_noops=False, **stride)
        self.solver_full = UnrollDataset(episodes, full, text)
        self.context_steps = config.discriminator_config().context_steps
        self.rng = np.random.default_rng([config.seed, seed])
        self.batches = 0

    def _batch(self, datasets, context_steps: int = 0):
        """Returns a BC batch; with `context_steps`, a `DemoBatch` with the steps before each unroll."""
        import torch

        from training.agent.data import collate
        from training.rl.interactive import DemoBatch, demo_context, stack_contexts

        b = self.config.batch_size
        sets = [datasets[i % len(datasets)] for i in range(b)]
        picks = [(d, int(self.rng.integers(len(d)))) for d in sets]
        generator = torch.Generator().manual_seed(int(self.rng.integers(2**31)))
        batch = collate([d[i] for d, i in picks], self.solver.candidates, generator)
        if not context_steps:
            return batch
        return DemoBatch(batch, stack_contexts([demo_context(d, i, context_steps) for d, i in picks]))

    def run(self, server, queues: dict) -> int:
        """Feeds the bc and demo queues until the run stops; returns the batches made."""
        import ray

        while not ray.get(server.status.remote())[0]:
            # without BC (G·A) nobody takes the bc queue: feeding it would block the demo queue
            if self.config.bc:
                _deliver(self._batch([self.solver, self.setter]), {"bc": queues["bc"]}, server)
            demo = self._batch([self.solver_full], self.context_steps)
            _deliver(demo, {"demo": queues["demo"]}, server)
            self.batches += 1
        return self.batches


class OnlineRayActor:
    """An interactive or setter-replay actor (`training.rl.interactive.OnlineActor`) feeding both learners."""

    def __init__(self, config: GailTrainConfig, index: int, setter_replay: bool) -> None:
        _single_thread()
        import torch

        from recordings.reader import SessionReader
        from training.agent.configuration import make_config
        from training.agent.modeling import Agent
        from training.agent.trainer import session_dirs
        from training.rl.discriminator import Discriminator
        from training.rl.interactive import ActorConfig, OnlineActor

        demos = [e for d in session_dirs(config.data) for e in SessionReader(d)] if setter_replay else None
        actor = ActorConfig(
            unroll=config.unroll,
            episode_steps=config.episode_steps,
            setter_replay=setter_replay,
            dagger=config.dagger,
            dagger_answers=config.dagger_answers,
            dagger_answer_until_said=config.dagger_answer_until_said,
            dagger_fetch=config.dagger_fetch,
            replay_ends_with_recording=config.replay_ends_with_recording,
            condense_noops=config.online_condense_noops,
            seed=config.seed * 1000 + index,
            envs=config.actor_envs,
            action_repeat=config.action_repeat,
        )
        torch.manual_seed(config.seed)
        agent = Agent(make_config(config.preset, config.variant, **config.agent))
        self.actor = OnlineActor(actor, agent, Discriminator(config.discriminator_config()), demos)
        self.versions = {"agent": -1, "reward_model": -1}
        self.steps = 0

    def _sync(self, server) -> None:
        import ray

        for name in self.versions:
            version, ref = ray.get(server.latest.remote(name))
            if ref is not None and version > self.versions[name]:
                state = _torch_state(ray.get(ref[0]))
                module = self.actor.agent if name == "agent" else self.actor.reward_model.model
                module.load_state_dict(state)
                self.versions[name] = version

    def run(self, server, queues: dict) -> dict:
        """Plays unrolls until the run stops; returns steps played and finished episodes' returns."""
        import ray

        while not ray.get(server.status.remote())[0]:
            if not self.actor.ready:  # new weights between rounds: a round's unrolls share one version
                self._sync(server)
            unroll = self.actor.unroll()
            unroll["agent_version"] = np.int64(self.versions["agent"])
            self.steps += self.actor.config.unroll
            _deliver(unroll, {"agent": queues["agent"], "reward": queues["reward"]}, server)
        self.actor.close()
        return {"env_steps": self.steps, "episodes": self.actor.episodes, "returns": self.actor.returns}


class _Learner:
    """What both learners share: a run directory, checkpoints, metrics and parameter pushes."""

    name = ""

    def _setup(self, config: GailTrainConfig, module, optimizer, resume: bool) -> None:
        import torch
        from safetensors.torch import load_file

        from training.agent.trainer import _load_optimizer, _truncate_metrics, trainer_seconds

        self.config, self.module, self.optimizer = config, module, optimizer
        self.root = Path(config.out) / self.name
        self.step, self.trained_s = 0, 0.0
        last = self.root / "checkpoints" / "last"
        if resume and last.is_file():
            checkpoint = self.root / "checkpoints" / last.read_text(encoding="utf-8").strip()
            from safetensors.torch import load_model

            load_model(module, str(checkpoint / "model.safetensors"))
            trainer = json.loads((checkpoint / "trainer.json").read_text(encoding="utf-8"))
            tensors = load_file(str(checkpoint / "optimizer.safetensors"))
            torch.set_rng_state(tensors.pop("torch_rng_state"))
            _load_optimizer(optimizer, tensors, trainer["param_groups"])
            self.step = int(trainer["step"])
            self.trained_s = trainer_seconds(trainer)
            _truncate_metrics(self.root / "metrics.jsonl", self.step)
        self.root.mkdir(parents=True, exist_ok=True)

    def _publish(self, server) -> None:
        import ray

        server.push.remote(self.name, self.step, [ray.put(_numpy_state(self.module))])

    def _save(self, seconds: float) -> Path:
        """Checkpoints the learner and returns the directory; `seconds`: its seconds of training so far,
        over all resumes."""
        from training.agent.trainer import save_checkpoint

        config = self.config
        return save_checkpoint(
            self.root,
            self.step,
            self.module,
            self.optimizer,
            (0, 0),
            config.keep_checkpoints,
            0,
            seconds,
            precision="bf16" if _bf16(config) else "fp32",
        )

    def _train(self, server, learn_step, queues: tuple[str, ...]) -> list[dict]:
        """Runs `learn_step()` (one update, returning its loss terms) to `config.steps`, publishing the
        parameters after each, logging and checkpointing on schedule; closes `queues` at the end."""
        config = self.config
        self._publish(server)
        lines, start = [], time.perf_counter() - self.trained_s  # the budget counts across resumes
        budget = config.time_budget_s
        while self.step < config.steps:
            terms = learn_step()
            self.step += 1
            self._publish(server)
            final = self.step == config.steps or bool(budget and time.perf_counter() - start >= budget)
            if self.step % config.log_every == 0 or final:
                lines.append(self._log(terms, start))
            if self.step % config.checkpoint_every == 0 or final:
                self._save(time.perf_counter() - start)
            if final:
                break
        for name in queues:
            server.close.remote(name)
        return lines

    def _log(self, terms: dict, start: float) -> dict:
        line = {"step": self.step, **{k: round(v, 6) for k, v in terms.items()}}
        line["wall_s"] = round(time.perf_counter() - start, 3)
        with open(self.root / "metrics.jsonl", "a", encoding="utf-8") as f:
            f.write(json.dumps(line) + "\n")
        return line


class AgentLearner(_Learner):
    """Updates the agent: BC on demonstration batches, V-trace on online solver unrolls."""

    name = "agent"

    def __init__(self, config: GailTrainConfig, resume: bool) -> None:
        import torch

        from training.agent.configuration import make_config
        from training.agent.modeling import Agent

        torch.manual_seed(config.seed)
        agent = Agent(make_config(config.preset, config.variant, **config.agent)).train()
        if config.init_from is not None:
            from training.agent.policy import init_weights

            init_weights(agent, config.init_from)  # a resumed run's checkpoint overrides it in _setup
        if config.value_at_chance:
            from training.rl.interactive import start_value_at_chance

            start_value_at_chance(agent, config.gamma)  # likewise
        optimizer = torch.optim.Adam(agent.parameters(), lr=config.lr, betas=config.betas)
        self._setup(config, agent, optimizer, resume)

    def _save(self, seconds: float) -> Path:
        """Checkpoints the agent with its action repeat beside the weights, so probes play it as it acted."""
        from training.rl.action_repeat import write_action_repeat

        directory = super()._save(seconds)
        write_action_repeat(directory, self.config.action_repeat)
        return directory

    def start_step(self) -> int:
        return self.step

    def run(self, server, queues: dict) -> list[dict]:
        """Trains to `config.steps`, publishing parameters each step; returns the metrics lines."""
        from training.rl.interactive import LearnerConfig, agent_learner_step, stack_unrolls

        config = self.config
        learner = LearnerConfig(
            bc=config.bc,
            rl=config.rl,
            gamma=config.gamma,
            entropy_cost=config.entropy_cost,
            vtrace_ratios=config.vtrace_ratios,
            bf16=_bf16(config),
        )

        def learn_step() -> dict:
            bc = queues["bc"].get() if config.bc else None
            online = stack_unrolls([queues["agent"].get() for _ in range(config.batch_size)])
            return agent_learner_step(self.module, self.optimizer, learner, bc, online)

        return self._train(server, learn_step, ("bc", "agent"))


def _bf16(config: GailTrainConfig) -> bool:
    """Whether a learner of this run computes in bfloat16 (`RunConfig.precision` on the CPU it runs on)."""
    import torch

    from training.agent.trainer import resolve_precision

    return resolve_precision(config.precision, torch.device("cpu")) is not None


class RewardLearner(_Learner):
    """Updates the reward model: LM on demonstrations, GAIL on demonstrations against the agent's unrolls."""

    name = "reward_model"

    def __init__(self, config: GailTrainConfig, resume: bool) -> None:
        import torch

        from training.rl.discriminator import Discriminator, init_from_policy

        torch.manual_seed(config.seed + 1)
        model = Discriminator(config.discriminator_config()).train()
        if config.reward_init_from is not None:
            init_from_policy(model, config.reward_init_from)  # a resumed run's checkpoint overrides it
        optimizer = torch.optim.Adam(model.parameters(), lr=config.reward_lr, betas=config.reward_betas)
        self._setup(config, model, optimizer, resume)
        self.generator = torch.Generator().manual_seed(config.seed * 1_000_003 + self.step)

    def run(self, server, queues: dict) -> list[dict]:
        """Trains to `config.steps`; returns the metrics lines."""
        from training.rl.interactive import reward_learner_step, stack_unrolls

        config = self.config
        bf16 = _bf16(config)

        def learn_step() -> dict:
            demo = queues["demo"].get()
            online = stack_unrolls([queues["reward"].get() for _ in range(config.batch_size)])
            return reward_learner_step(self.module, self.optimizer, demo, online, self.generator, bf16)

        return self._train(server, learn_step, ("demo", "reward"))


class ProbeActor:
    """Runs the scripted probe tasks on the newest agent every `probe_every` versions (logged)."""

    def __init__(self, config: GailTrainConfig) -> None:
        _single_thread()
        self.config = config
        self.path = Path(config.out) / "probes.jsonl"

    def run(self, server) -> int:
        """Evaluates new agent versions until the run stops; returns how many it evaluated."""
        import ray

        from training.agent.configuration import make_config
        from training.agent.modeling import Agent
        from training.agent.policy import save_agent
        from training.rl.action_repeat import write_action_repeat

        config, evaluated = self.config, 0
        done = -config.probe_every  # so that the first version (step 0) is evaluated
        agent = Agent(make_config(config.preset, config.variant, **config.agent))
        directory = Path(config.out) / "probe_agent"
        while not ray.get(server.status.remote())[0]:
            version, ref = ray.get(server.latest.remote("agent"))
            if ref is None or version < done + config.probe_every:
                time.sleep(0.5)
                continue
            agent.load_state_dict(_torch_state(ray.get(ref[0])))
            save_agent(agent, directory)
            write_action_repeat(directory, config.action_repeat)  # probes play it at its rate
            scores = probe_scores(str(directory), config.probe_episodes, config.seed)
            with open(self.path, "a", encoding="utf-8") as f:
                f.write(json.dumps({"agent_step": version, **scores}) + "\n")
            done, evaluated = version, evaluated + 1
        return evaluated


def probe_scores(solver: str, episodes: int, seed: int) -> dict[str, float]:
    """Returns the success rate of each of the six probe tasks for a checkpoint directory."""
    from training.probe_eval import PROBE_KINDS, ProbeJob, play_probes

    jobs = [ProbeJob(kind, i, seed, solver) for kind in PROBE_KINDS for i in range(episodes)]
    results = play_probes(jobs)  # batched over episodes: one forward per step for all of them
    return {kind: float(np.mean([r.success for r in results if r.kind == kind])) for kind in PROBE_KINDS}


def _wait_started(actors: list, timeout_s: float) -> None:
    """Waits for every actor's constructor; a worker that never starts is an error, not a silent hang."""
    import ray

    ready, pending = ray.wait(
        [a.__ray_ready__.remote() for a in actors], num_returns=len(actors), timeout=timeout_s
    )
    if pending:
        raise RuntimeError(
            f"{len(pending)} of {len(actors)} Ray actors did not start within {timeout_s:.0f} s (see the raylet "
            "log under /tmp/ray/session_latest/logs); on a loaded machine raise STARTUP_TIMEOUT_S or use fewer actors"
        )
    ray.get(ready)  # re-raises a constructor's exception (a bad data directory, say)


def _check_cpus(config: GailTrainConfig, available: float) -> None:
    """Raises ValueError when the run's actors reserve more CPUs than Ray has: Ray would leave the last ones
    pending (a hang until the start-up timeout), not run them slowly."""
    actors = 2 + config.dataset_actors + config.online_actors + (1 if config.probe_every else 0)
    if actors * config.actor_cpus > available + 1e-9:
        fits = int(available / actors * 100) / 100
        raise ValueError(
            f"GailTrainConfig.actor_cpus: {config.actor_cpus} x {actors} actors (2 learners, "
            f"{config.dataset_actors} dataset, {config.online_actors} online"
            f"{', 1 probe' if config.probe_every else ''}) = {actors * config.actor_cpus:g} CPUs, but Ray has "
            f"{available:g}; set actor_cpus <= {fits:g} or use fewer actors"
        )


def _await_learners(
    learning: list, others: list, server, queues: dict, stall_timeout_s: float, poll_s: float = 2.0
) -> list:
    """Returns both learners' results. An actor that fails raises its error here at once (its learners would
    otherwise wait on its queue for ever), and learners that take no step for `stall_timeout_s` (0: no limit)
    are a RuntimeError naming each learner's step and each queue's fill, not a silent hang."""
    import ray

    everything = [*learning, *others]
    seen, since = None, time.monotonic()
    while True:
        ready, _ = ray.wait(everything, num_returns=len(everything), timeout=poll_s)
        for ref in ready:
            if ref not in learning:
                ray.get(ref)  # re-raises an actor's exception; one that returned early is fine
        if all(ref in ready for ref in learning):
            return ray.get(learning)
        steps = ray.get(server.steps.remote())
        if steps != seen:
            seen, since = steps, time.monotonic()
        elif stall_timeout_s and time.monotonic() - since > stall_timeout_s:
            fill = {name: q.qsize() for name, q in queues.items()}
            raise RuntimeError(
                f"no learner step in {stall_timeout_s:.0f} s (GailTrainConfig.stall_timeout_s): learner steps "
                f"{steps or 'none yet'}, queue fill {fill}; an actor or learner is blocked (see the worker "
                "logs under /tmp/ray/session_latest/logs)"
            )


def train_gail(config: GailTrainConfig, resume: bool = False, ray_address: str | None = None) -> dict:
    """Runs (or, with `resume`, continues) interactive training on Ray; returns both learners' metrics."""
    import ray
    from ray.util.queue import Queue

    run = Path(config.out)
    record = config.to_dict()
    if resume and (run / TRAIN_CONFIG).is_file():
        saved = _with_legacy_settings(json.loads((run / TRAIN_CONFIG).read_text(encoding="utf-8")))
        keys = ("preset", "variant", "agent", "discriminator", "discriminator_overrides", "action_repeat")
        if any(saved.get(k) != record.get(k) for k in keys):
            raise ValueError(
                f"{run}: trained with other agent or reward-model sizes or another action_repeat; resume "
                "with the same config"
            )
        from training.agent.trainer import check_budget

        for name in ("agent", "reward_model"):
            check_budget(run / name, config.time_budget_s, _trained_seconds(run / name))
    elif (run / "agent" / "checkpoints").exists():
        raise FileExistsError(f"{run}: already has checkpoints; pass --resume or a new out directory")
    if config.reward_init_from is not None:  # refused here, by name, rather than inside a Ray actor
        from training.rl.discriminator import Discriminator, init_from_policy

        init_from_policy(Discriminator(config.discriminator_config()), config.reward_init_from)
    run.mkdir(parents=True, exist_ok=True)
    (run / TRAIN_CONFIG).write_text(json.dumps(record, indent=1, sort_keys=True), encoding="utf-8")

    started = not ray.is_initialized()
    if started:
        env = {"env_vars": ACTOR_ENV}
        if ray_address:
            ray.init(address=ray_address, runtime_env=env)
        else:
            ray.init(num_cpus=2, runtime_env=env, include_dashboard=False, log_to_driver=False)
    try:
        _check_cpus(config, ray.cluster_resources().get("CPU", 0.0))
        options = {"num_cpus": config.actor_cpus, "runtime_env": {"env_vars": ACTOR_ENV}}
        server = ray.remote(ParameterServer).options(num_cpus=0).remote()
        queue_opts = {"num_cpus": 0}
        queues = {n: Queue(maxsize=config.queue_size, actor_options=queue_opts) for n in ("bc", "demo")}
        for n in ("agent", "reward"):  # online unrolls: a learner step takes B of them
            queues[n] = Queue(maxsize=config.queue_size * config.batch_size, actor_options=queue_opts)
        agent_learner = ray.remote(AgentLearner).options(**options).remote(config, resume)
        reward_learner = ray.remote(RewardLearner).options(**options).remote(config, resume)
        datasets = [
            ray.remote(DatasetActor).options(**options).remote(config, i)
            for i in range(config.dataset_actors)
        ]
        online = [
            ray.remote(OnlineRayActor).options(**options).remote(config, i, i < config.replay_actors)
            for i in range(config.online_actors)
        ]
        _wait_started([agent_learner, reward_learner, *datasets, *online], STARTUP_TIMEOUT_S)
        learning = [agent_learner.run.remote(server, queues), reward_learner.run.remote(server, queues)]
        acting = [d.run.remote(server, queues) for d in datasets] + [
            a.run.remote(server, queues) for a in online
        ]
        probing = []
        if config.probe_every:
            probing = [ray.remote(ProbeActor).options(**options).remote(config).run.remote(server)]
        agent_lines, reward_lines = _await_learners(
            learning, acting + probing, server, queues, config.stall_timeout_s
        )
        server.request_stop.remote()
        results = ray.get(acting + probing)
        online_results = results[len(datasets) : len(datasets) + len(online)]
        return {
            "agent": agent_lines,
            "reward_model": reward_lines,
            "env_steps": int(sum(r["env_steps"] for r in online_results)),
            "episodes": int(sum(r["episodes"] for r in online_results)),
            "returns": [x for r in online_results for x in r["returns"]],
        }
    finally:
        if started:
            ray.shutdown()


def _trained_seconds(root: Path) -> float:
    """The seconds of training a learner's last checkpoint records (0 when it has none)."""
    from training.agent.trainer import trainer_seconds

    last = root / "checkpoints" / "last"
    if not last.is_file():
        return 0.0
    trainer = root / "checkpoints" / last.read_text(encoding="utf-8").strip() / "trainer.json"
    return trainer_seconds(json.loads(trainer.read_text(encoding="utf-8")))


LEGACY_SETTINGS = {"action_repeat": 1, "vtrace_ratios": "joint"}
"""What a run whose saved config predates these fields (issue 29) trained with."""
LEGACY_DISCRIMINATOR = {"history": 8, "carry_history": False}
"""The reward-model settings of those runs (the presets' defaults then)."""


def _with_legacy_settings(saved: dict) -> dict:
    """Returns a saved run config with the settings it trained with made explicit where it predates
    `action_repeat`, so that resuming it does not switch it to today's defaults (nor change its reward
    model's shape)."""
    if "action_repeat" in saved:
        return saved
    overrides = {**LEGACY_DISCRIMINATOR, **saved.get("discriminator_overrides", {})}
    return {**LEGACY_SETTINGS, **saved, "discriminator_overrides": overrides}


def resume_gail(
    run: str | Path,
    steps: int | None = None,
    ray_address: str | None = None,
    time_budget_s: float | None = None,
) -> dict:
    """Continues a run from its directory alone (its saved config), optionally to a new step count or a
    new `time_budget_s` (each learner's seconds of training in all, counting those before the resume)."""
    saved = _with_legacy_settings(json.loads((Path(run) / TRAIN_CONFIG).read_text(encoding="utf-8")))
    values = {**saved, "out": str(run), **({"steps": steps} if steps else {})}
    if time_budget_s is not None:
        values["time_budget_s"] = time_budget_s
    return train_gail(GailTrainConfig.from_dict(values), resume=True, ray_address=ray_address)


def main(
    config_path: str | None,
    resume: str | None,
    steps: int | None,
    ray_address: str | None,
    time_budget_s: float | None = None,
) -> int:
    """`playroom train GAIL.yaml | --resume RUN_DIR [--steps N] [--time-budget S] [--ray-address ADDR]`."""
    if resume:
        result = resume_gail(resume, steps, ray_address, time_budget_s)
    else:
        config = GailTrainConfig.from_yaml(config_path)
        overrides = {"steps": steps} if steps else {}
        if time_budget_s is not None:
            overrides["time_budget_s"] = time_budget_s
        if overrides:
            config = GailTrainConfig(**{**asdict(config), **overrides})
        result = train_gail(config, ray_address=ray_address)
    last = (result["agent"] or [{}])[-1]
    print(
        json.dumps(
            {
                "agent": last,
                "reward_model": (result["reward_model"] or [{}])[-1],
                "env_steps": result["env_steps"],
            }
        )
    )
    return 0
