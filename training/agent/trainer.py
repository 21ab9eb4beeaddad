"""Behavioural-cloning training of the agent, with checkpoints that resume bit-identically.

Paper, appendix "Agent Training": Adam (lr 1e-4, beta1 0, beta2 0.999), unroll 50, the BC, LM and OV
losses of `training.agent.losses`. `train(config)` runs `config.steps` optimiser steps over the unrolls of
recorded sessions and writes a run directory:

    OUT/train_config.json           the TrainConfig and the resolved AgentConfig
    OUT/metrics.jsonl               one line per logged step: every loss term
    OUT/checkpoints/step_00000100/  model.safetensors + config.json (a `Policy` checkpoint),
                                    optimizer.safetensors, trainer.json (step, data cursor, RNG state,
                                    seconds trained)
    OUT/checkpoints/last            the newest checkpoint's directory name

Determinism: the model is initialised from `torch.manual_seed(seed)`; batches are drawn without
replacement from a per-epoch permutation seeded by (seed, epoch), and Object-in-View pairs from a
generator seeded by (seed, step). The data cursor (epoch, position) and the global torch RNG state are
checkpointed, so `train(..., resume=True)` continues from the run directory alone, and on CPU 2 + 2 steps
give the same weights as 4 (tested). Checkpoints are written to a temporary directory and renamed.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import torch
from safetensors.torch import load_file, save_file

from recordings.reader import SessionReader
from recordings.unroll import UnrollConfig
from training.agent.configuration import AgentConfig
from training.agent.data import UnrollDataset, collate, to_device
from training.agent.losses import compute_losses
from training.agent.modeling import Agent, AgentState
from training.agent.policy import init_weights, load_agent, save_agent
from training.config_overlay import resolve_config
from training.run_config import RunConfig

TRAIN_CONFIG = "train_config.json"
MEMORY = "memory.safetensors"
"""A checkpoint's stored unroll memories (`TrainConfig.carry_memory`)."""


@dataclass(frozen=True)
class TrainConfig(RunConfig):
    """One BC training run; the fields it shares with a GAIL run are `training.run_config.RunConfig`'s."""

    role: str = "solver"
    """Whose trajectories to imitate: "solver" or "setter"."""
    beta1: float = 0.0
    """Adam beta1 (paper: 0)."""
    beta2: float = 0.999
    """Adam beta2 (paper: 0.999)."""
    keep_every: int = 0
    """Checkpoints at multiples of this step are never deleted (milestones to compare later); 0 for none."""
    validation_data: tuple[str, ...] = ()
    """Held-out session directories: BC validation losses (and setter metrics) every `eval_every` steps."""
    eval_every: int = 0
    """Steps between periodic evaluations (0: none); each one also writes a checkpoint."""
    eval_probe_episodes: int = 0
    """Episodes per probe task in each periodic evaluation (0: no probe run; solver runs only)."""
    eval_probe_kinds: tuple[str, ...] = ("colour", "existence", "count", "go", "lift", "position")
    """Probe tasks of the periodic probe run (paper's six by default)."""
    eval_setter_episodes: int = 8
    """Held-out episodes the checkpoint plays as setter in each evaluation (setter runs only)."""
    eval_setter_steps: int = 300
    """Steps each setter evaluation episode may take before its first utterance (10 s at 30 Hz)."""
    eval_workers: int = 1
    """Processes for the periodic probe run."""
    frames_on_disk: bool = False
    """Keep the training frames in `OUT/cache/frames.u8` (memory-mapped) instead of process memory."""
    timeline: bool = True
    """Also log every metric to a Rerun timeline, `OUT/timeline/from_step_N.rrd` (open with `rerun`)."""
    unroll_cache: bool = False
    """Build each session's unrolls once into `SESSION/.unrolls/` (over all cores) and memory-map them
    (`training.agent.session_cache`): later runs and resumes skip decoding. Unrolls are then cut per
    session, so the batches differ from those of a run without the cache."""
    device: str = "auto"
    """Where the learner runs: "auto" (CUDA when present, else the CPU), "cpu", "cuda" or "cuda:N". Data,
    checkpoints and the stored memory stay on the CPU. Resumes are bit-identical on the CPU; CUDA kernels
    need not be."""
    carry_memory: bool = False
    """Start each unroll from the memory its predecessor in the same episode ended with when it was last
    trained (the "stored state" of R2D2, Kapturowski et al. 2019), instead of zeros (the paper's BC says
    nothing of this; False is what earlier runs did). The acting policy carries its memory through whole
    episodes, so an agent trained from zero memory every `unroll` steps meets, past its first unroll, a
    memory it never saw in training. The stored states are kept in each checkpoint."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.role not in ("solver", "setter"):
            raise ValueError(f"TrainConfig.role: {self.role!r}; allowed: solver, setter")
        if isinstance(self.keep_every, bool) or not isinstance(self.keep_every, int) or self.keep_every < 0:
            raise ValueError(
                f"TrainConfig.keep_every: {self.keep_every!r}; need an int >= 0 (0: no milestones)"
            )
        object.__setattr__(self, "validation_data", tuple(str(d) for d in self.validation_data))
        object.__setattr__(self, "eval_probe_kinds", tuple(self.eval_probe_kinds))
        for name in ("eval_every", "eval_probe_episodes", "eval_setter_episodes", "eval_setter_steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"TrainConfig.{name}: {value!r}; need an integer >= 0 (0 turns it off)")
        if not (self.device in ("auto", "cpu", "cuda") or self.device.startswith("cuda:")):
            raise ValueError(f"TrainConfig.device: {self.device!r}; allowed: auto, cpu, cuda, cuda:N")
        if self.eval_workers < 1:
            raise ValueError(f"TrainConfig.eval_workers: {self.eval_workers!r}; need >= 1")
        if not (self.lr > 0 and 0 <= self.beta1 < 1 and 0 <= self.beta2 < 1):
            raise ValueError("TrainConfig: need lr > 0 and betas in [0, 1) (paper: 1e-4, 0, 0.999)")
        self.agent_config()  # validates preset, variant and overrides

    @classmethod
    def from_yaml(cls, path: str | Path) -> TrainConfig:
        """Returns the config of a YAML file of TrainConfig fields, or of an overlay on one.

        An overlay names its base file (`base: ../train/bundled_small_ba.yaml`, relative to the overlay)
        and states only the keys that differ; a mapping such as `agent:` merges key by key into the
        base's (`training.config_overlay.resolve_config`). A key that is not a TrainConfig field, in the
        file or any of its bases, is an error naming it; so are a missing base and a cycle of bases.
        """
        values = resolve_config(path, fields={*cls.__dataclass_fields__, "kind"}, owner=cls.__name__)
        kind = values.pop("kind", "bc")
        if kind != "bc":
            raise ValueError(
                f"{path}: kind {kind!r}; a TrainConfig is kind: bc (kind: gail is a GailTrainConfig)"
            )
        return cls(**values)


def _permutation(seed: int, epoch: int, n: int) -> list[int]:
    return torch.randperm(n, generator=torch.Generator().manual_seed(seed * 1_000_003 + epoch)).tolist()


def _optimizer_tensors(optimizer: torch.optim.Optimizer) -> tuple[dict[str, torch.Tensor], list]:
    state = optimizer.state_dict()
    tensors = {f"{i}/{k}": v.cpu().contiguous() for i, s in state["state"].items() for k, v in s.items()}
    return tensors, state["param_groups"]


def _load_optimizer(optimizer: torch.optim.Optimizer, tensors: dict[str, torch.Tensor], groups: list) -> None:
    state: dict[int, dict] = {}
    for key, value in tensors.items():
        index, name = key.split("/")
        state.setdefault(int(index), {})[name] = value
    optimizer.load_state_dict({"state": state, "param_groups": groups})


def save_checkpoint(
    run: Path,
    step: int,
    agent: Agent,
    optimizer,
    cursor: tuple[int, int],
    keep: int,
    keep_every: int = 0,
    train_seconds: float = 0.0,
    memory: AgentState | None = None,
    precision: str = "fp32",
) -> Path:
    """Writes a checkpoint atomically, points `last` at it and deletes the oldest beyond `keep`, except
    milestones (steps that are multiples of `keep_every`, when it is not 0). `train_seconds`: the seconds
    of training up to it, over all resumes (what `time_budget_s` counts)."""
    root = run / "checkpoints"
    final = root / f"step_{step:08d}"
    tmp = root / f".{final.name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    on_cpu = next(agent.parameters()).device.type == "cpu"
    save_agent(agent if on_cpu else copy.deepcopy(agent).cpu(), tmp)
    tensors, groups = _optimizer_tensors(optimizer)
    tensors["torch_rng_state"] = torch.get_rng_state()
    save_file(tensors, str(tmp / "optimizer.safetensors"))
    if memory is not None:  # `carry_memory`'s stored states, one per unroll
        save_file({"h": memory.h.contiguous(), "c": memory.c.contiguous()}, str(tmp / MEMORY))
    trainer = {
        "step": step,
        "epoch": cursor[0],
        "position": cursor[1],
        "train_seconds": round(train_seconds, 3),
        "precision": precision,
        "param_groups": groups,
    }
    (tmp / "trainer.json").write_text(json.dumps(trainer, indent=1), encoding="utf-8")
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    (root / ".last.tmp").write_text(final.name, encoding="utf-8")
    os.replace(root / ".last.tmp", root / "last")
    for old in sorted(p for p in root.glob("step_*") if p.is_dir())[:-keep]:
        if not (keep_every and int(old.name.removeprefix("step_")) % keep_every == 0):
            shutil.rmtree(old)
    return final


def train(config: TrainConfig, resume: bool = False, progress: bool = False) -> list[dict]:
    """Trains (or, with `resume`, continues) a run; returns the metrics lines written by this call."""
    run = Path(config.out)
    agent_config = config.agent_config()
    record = {"train": asdict(config), "agent": agent_config.to_dict()}
    last = run / "checkpoints" / "last"
    if resume and last.is_file():
        saved = json.loads((run / TRAIN_CONFIG).read_text(encoding="utf-8"))
        # A field added since the run began is at its default in a saved config that lacks it.
        if AgentConfig.from_dict(saved["agent"]).to_dict() != record["agent"]:
            raise ValueError(
                f"{run}: the run was trained with another AgentConfig; resume with the same config"
            )
        checkpoint = run / "checkpoints" / last.read_text(encoding="utf-8").strip()
        agent, _ = load_agent(checkpoint)
        agent.train()
        trainer = json.loads((checkpoint / "trainer.json").read_text(encoding="utf-8"))
        step, cursor = trainer["step"], (trainer["epoch"], trainer["position"])
        check_budget(run, config.time_budget_s, trainer_seconds(trainer))
    else:
        if (run / "checkpoints").exists() and not resume:
            raise FileExistsError(
                f"{run}: already has checkpoints; pass resume=True (--resume) or a new --out"
            )
        run.mkdir(parents=True, exist_ok=True)
        (run / TRAIN_CONFIG).write_text(json.dumps(record, indent=1, sort_keys=True), encoding="utf-8")
        torch.manual_seed(config.seed)
        agent = Agent(agent_config).train()
        if config.init_from is not None:
            init_weights(agent, config.init_from)
        step, cursor, trainer = 0, (0, 0), None

    device = resolve_device(config.device)
    agent.to(device)
    low_precision = resolve_precision(config.precision, device)
    precision = "fp32" if low_precision is None else "bf16"
    optimizer = torch.optim.Adam(agent.parameters(), lr=config.lr, betas=(config.beta1, config.beta2))
    if trainer is not None:
        tensors = load_file(str(checkpoint / "optimizer.safetensors"))
        torch.set_rng_state(tensors.pop("torch_rng_state"))
        _load_optimizer(optimizer, tensors, trainer["param_groups"])
        _truncate_metrics(run / "metrics.jsonl", step)

    unrolls = UnrollConfig(length=config.unroll, role=config.role)
    frames_file = None
    if config.frames_on_disk:
        (run / "cache").mkdir(exist_ok=True)
        frames_file = run / "cache" / "frames.u8"
    referents = agent_config.referent_weight > 0
    cells = agent_config.view_map_weight > 0
    bearings = agent_config.bearing_weight > 0
    held_out = _episodes(config.validation_data)
    if config.unroll_cache:
        from training.agent import session_cache

        def cached(directories):
            sessions = session_dirs(directories)
            caches = session_cache.prepare(
                sessions, unrolls, agent_config.text_tokens, referents, os.cpu_count() or 1, cells, bearings
            )
            return session_cache.CachedUnrolls(caches)

        dataset = cached(config.data)
        validation = cached(config.validation_data) if held_out else None
    else:
        dataset = UnrollDataset(
            _episodes(config.data),
            unrolls,
            agent_config.text_tokens,
            frames_file,
            referents=referents,
            cells=cells,
            bearings=bearings,
        )
        validation = (
            UnrollDataset(
                held_out,
                unrolls,
                agent_config.text_tokens,
                referents=referents,
                cells=cells,
                bearings=bearings,
            )
            if held_out
            else None
        )
    memory = _stored_memory(agent, len(dataset), checkpoint if trainer is not None else None)
    log = _MetricsLog(run, step, config.timeline)
    written: list[dict] = []
    epoch, position = cursor
    order = _permutation(config.seed, epoch, len(dataset))
    start = time.perf_counter() - (trainer_seconds(trainer) if trainer is not None else 0.0)
    bar = _progress(config.steps, step, progress, precision)
    while step < config.steps:
        indices = []
        while len(indices) < config.batch_size:
            if position >= len(order):
                epoch, position = epoch + 1, 0
                order = _permutation(config.seed, epoch, len(dataset))
            take = order[position : position + config.batch_size - len(indices)]
            indices += take
            position += len(take)
        generator = torch.Generator().manual_seed(config.seed * 1_000_003 + step)
        batch = to_device(collate([dataset[i] for i in indices], dataset.candidates, generator), device)
        if config.carry_memory:
            state = AgentState(memory.h[indices].to(device), memory.c[indices].to(device))
        else:
            state = agent.initial_state(config.batch_size)
        with torch.autocast(device.type, dtype=torch.bfloat16, enabled=low_precision is not None):
            losses = compute_losses(agent, batch, state)
        if config.carry_memory:  # unroll i + 1 continues unroll i (or starts an episode: `first` resets it)
            following = torch.tensor(indices) + 1
            keep = following < len(dataset)
            memory.h[following[keep]] = losses.state.h.detach().cpu()[keep]
            memory.c[following[keep]] = losses.state.c.detach().cpu()[keep]
        optimizer.zero_grad(set_to_none=True)
        losses.total.backward()
        optimizer.step()
        step += 1
        bar.update()
        line = None
        budget = config.time_budget_s
        final = step == config.steps or bool(budget and time.perf_counter() - start >= budget)
        if step % config.log_every == 0 or final:
            line = {"step": step, **{k: round(float(v.detach()), 6) for k, v in losses.terms.items()}}
            bar.set_postfix(loss=f"{line['total']:.3f}", refresh=False)
        evaluate = config.eval_every and (step % config.eval_every == 0 or final)
        if evaluate or step % config.checkpoint_every == 0 or final:
            checkpoint = save_checkpoint(
                run, step, agent, optimizer, (epoch, position), config.keep_checkpoints,
                config.keep_every, time.perf_counter() - start, memory if config.carry_memory else None,
                precision,
            )  # fmt: skip
            if evaluate:
                line = (line or {"step": step}) | _evaluate(config, agent, checkpoint, validation, held_out)
        if line is not None:
            line["wall_s"] = round(time.perf_counter() - start, 3)
            log.write(line)
            written.append(line)
        if final:
            break
    bar.close()
    log.close()
    return written


def resolve_device(name: str) -> torch.device:
    """Returns the device of a `TrainConfig.device` value ("auto": CUDA when present, else the CPU)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise ValueError(f"TrainConfig.device: {name!r}, but this torch sees no CUDA device; use auto or cpu")
    return torch.device(name)


def native_bf16(device: torch.device) -> bool:
    """True when `device` multiplies bfloat16 natively: a CUDA device with bf16 support, or a CPU with AMX
    tiles (on a CPU without them, oneDNN emulates bf16 and autocast is slower than float32)."""
    if device.type == "cuda":
        return torch.cuda.is_bf16_supported()
    is_amx = getattr(torch.cpu, "_is_amx_tile_supported", None)
    return device.type == "cpu" and is_amx is not None and bool(is_amx())


def resolve_precision(name: str, device: torch.device) -> torch.dtype | None:
    """Returns the autocast dtype of a `RunConfig.precision` value on `device` (None: float32)."""
    if name == "fp32" or (name == "auto" and not native_bf16(device)):
        return None
    return torch.bfloat16


def _stored_memory(agent: Agent, unrolls: int, checkpoint: Path | None) -> AgentState:
    """Returns the stored memory of every unroll: a checkpoint's, else zeros (float (N, layers, H))."""
    if checkpoint is not None and (checkpoint / MEMORY).is_file():
        saved = load_file(str(checkpoint / MEMORY))
        if saved["h"].shape[0] == unrolls:
            return AgentState(saved["h"], saved["c"])
        raise ValueError(
            f"{checkpoint / MEMORY}: stored memory of {saved['h'].shape[0]} unrolls, the data has {unrolls}; "
            "resume with the data the run was trained on"
        )
    return agent.initial_state(unrolls)


def session_dirs(directories: tuple[str, ...]) -> list[Path]:
    """Returns the session directories of `data` entries: a session itself, or a `playroom generate`
    output directory, which stands for all its sessions in order (`recordings.reader.iter_sessions`)."""
    from recordings.reader import iter_sessions

    out: list[Path] = []
    for d in map(Path, directories):
        # A missing directory stays as it is: SessionReader names it.
        out.extend([session.root for session in iter_sessions(d)] if d.is_dir() else [d])
    return out


def _episodes(directories: tuple[str, ...]) -> list:
    return [e for d in session_dirs(directories) for e in SessionReader(d)]


def _evaluate(config: TrainConfig, agent: Agent, checkpoint: Path, validation, held_out: list) -> dict:
    """Returns the periodic evaluation's numbers (`training.agent.periodic_eval`)."""
    from training.agent import periodic_eval

    out: dict = {}
    if validation is not None:
        out |= periodic_eval.validation_losses(agent, validation, config.batch_size)
    if config.role == "solver" and config.eval_probe_episodes:
        out |= periodic_eval.probe_success(
            checkpoint, config.eval_probe_episodes, config.seed, config.eval_workers, config.eval_probe_kinds
        )
    if config.role == "setter" and held_out and config.eval_setter_episodes:
        out |= periodic_eval.setter_comparison(
            checkpoint, held_out[: config.eval_setter_episodes], config.seed, config.eval_setter_steps
        )
    return out


def _progress(total: int, done: int, enabled: bool, precision: str):
    """The progress bar, named with the precision it trains in (`precision: auto` trains in float32 on a CPU
    without native bf16, so a user sees which one a run got)."""
    from tqdm import tqdm

    desc = f"train ({precision})"
    return tqdm(total=total, initial=done, desc=desc, unit="step", disable=not enabled, dynamic_ncols=True)


class _MetricsLog:
    """Appends metrics lines to `metrics.jsonl` and, optionally, to a Rerun timeline of this invocation."""

    def __init__(self, run: Path, step: int, timeline: bool) -> None:
        self.path = run / "metrics.jsonl"
        self.stream = None
        if timeline:
            import rerun as rr

            (run / "timeline").mkdir(exist_ok=True)
            self.stream = rr.RecordingStream("playroom_train", recording_id=str(run.resolve()))
            self.stream.save(run / "timeline" / f"from_step_{step:08d}.rrd")

    def write(self, line: dict) -> None:
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(json.dumps(line) + "\n")
        if self.stream is not None:
            import rerun as rr

            self.stream.set_time("step", sequence=line["step"])
            for key, value in line.items():
                if key != "step" and isinstance(value, int | float):
                    self.stream.log(f"metrics/{key}", rr.Scalars(float(value)))

    def close(self) -> None:
        if self.stream is not None:
            self.stream.flush()
            self.stream.disconnect()


def trainer_seconds(trainer: dict) -> float:
    """The seconds of training a checkpoint's trainer.json records (0 for checkpoints written before it
    recorded them: those resume with their whole budget again, as they used to)."""
    return float(trainer.get("train_seconds", 0.0))


def check_budget(run: Path, budget: float, trained: float) -> None:
    """Refuses to resume a run whose `time_budget_s` its checkpoint has already spent."""
    if budget and trained >= budget:
        raise ValueError(
            f"{run}: time_budget_s {budget:g} s is spent ({trained:.1f} s trained to its last checkpoint); "
            "pass a larger --time-budget (seconds in all, counting those) to continue it"
        )


def resume_run(
    run: str | Path,
    steps: int | None = None,
    progress: bool = False,
    time_budget_s: float | None = None,
) -> list[dict]:
    """Continues a run from its directory alone (its saved TrainConfig), optionally to a new step count
    or a new `time_budget_s` (seconds of training in all, counting those before the resume)."""
    saved = json.loads((Path(run) / TRAIN_CONFIG).read_text(encoding="utf-8"))["train"]
    overrides = {"steps": steps} if steps else {}
    if time_budget_s is not None:
        overrides["time_budget_s"] = time_budget_s
    config = TrainConfig(**{**saved, "out": str(run), **overrides})
    return train(config, resume=True, progress=progress)


def main(argv: list[str] | None = None) -> int:
    """`python -m training.agent.trainer CONFIG.yaml | --resume RUN_DIR [--steps N]`."""
    import argparse

    parser = argparse.ArgumentParser(
        prog="training.agent.trainer", description="Behavioural-cloning training."
    )
    parser.add_argument(
        "config",
        nargs="?",
        help="TrainConfig YAML: configs/train/*.yaml, or an overlay in configs/experiments/",
    )
    parser.add_argument("--resume", metavar="RUN_DIR", help="continue this run directory")
    parser.add_argument("--steps", type=int, help="stop at this step instead of the config's")
    parser.add_argument(
        "--time-budget", type=float, metavar="SECONDS", help="seconds of training in all, over resumes"
    )
    args = parser.parse_args(argv)
    if bool(args.config) == bool(args.resume):
        parser.error("give either CONFIG.yaml or --resume RUN_DIR")
    if args.resume:
        resume_run(args.resume, args.steps, progress=True, time_budget_s=args.time_budget)
    else:
        config = TrainConfig.from_yaml(args.config)
        overrides = {"steps": args.steps} if args.steps else {}
        if args.time_budget is not None:
            overrides["time_budget_s"] = args.time_budget
        if overrides:
            config = TrainConfig(**{**asdict(config), **overrides})
        train(config, progress=True)
    return 0


def _truncate_metrics(path: Path, step: int) -> None:
    """Drops metrics lines logged after the checkpoint a run resumes from (they will be logged again)."""
    if path.is_file():
        lines = [ln for ln in path.read_text(encoding="utf-8").splitlines() if json.loads(ln)["step"] <= step]
        path.write_text("".join(ln + "\n" for ln in lines), encoding="utf-8")


if __name__ == "__main__":
    raise SystemExit(main())
