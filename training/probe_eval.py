"""`playroom eval probes`: the paper's six scripted probe tasks, run headless in parallel over cores.

Each episode: a probe room and task from `sim.tasks.make_probe`, a setter that says the rendered
instruction after the task's random delay, the solver under test, and the task's check as judge. Success
rates get Wilson 95% intervals and sit beside the paper's rows (section "Scripted Probe Tasks").
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

PROBE_KINDS = ("colour", "existence", "count", "go", "lift", "position")
"""The paper's six probe tasks, in the paper's column order."""
SOLVERS = ("scripted", "random", "default")
"""Solver names `--solver` accepts besides a checkpoint path."""


@dataclass(frozen=True)
class ProbeJob:
    """One probe episode to play."""

    kind: str
    """One of PROBE_KINDS."""
    index: int
    """Episode number within its kind."""
    seed: int
    """The run's seed; the episode's generator is seeded with (seed, kind, index)."""
    solver: str
    """Solver name or checkpoint path."""
    held_out: tuple[str, str] | None = None
    """(colour, type) of the paper's colour-object generalisation variant, e.g. ("orange", "rubber duck")."""


@dataclass(frozen=True)
class ProbeResult:
    """How one probe episode went."""

    kind: str
    index: int
    success: bool
    steps: int
    reason: str
    instruction: str
    answer: str


def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Returns the Wilson score 95% interval of a success rate (sensible at 0 and 1, unlike Wald's)."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def make_solver(name: str, rng: np.random.Generator):
    """Returns the solver player for a `--solver` value."""
    if name == "scripted":
        from sim.scripted import ScriptedSolver

        return ScriptedSolver(rng)
    if name == "random":
        from training.rollout import RandomPlayer

        return RandomPlayer(rng)
    if name == "default" or os.path.isdir(name):
        from training.policies import load_policy

        return load_policy(name, seed=int(rng.integers(2**31 - 1)))
    raise ValueError(f"--solver {name!r}; allowed: {', '.join(SOLVERS)} or a checkpoint directory")


def needs_pixels(name: str) -> bool:
    """Returns whether a solver reads the first-person image (trained policies do; scripted ones do not)."""
    return name not in ("scripted", "random")


_WORLDS: dict[bool, object] = {}


def _world(pixels: bool):
    if pixels not in _WORLDS:
        from sim import Playroom, SimConfig

        # Scripted and random solvers read no pixels: rendering nothing makes their episodes ~3x faster.
        _WORLDS[pixels] = Playroom(SimConfig(rendered_roles=("solver",) if pixels else ()))
    return _WORLDS[pixels]


def play_probe(job: ProbeJob) -> ProbeResult:
    """Plays one probe episode and returns its result (deterministic in the job)."""
    from sim.phrasing import render
    from sim.tasks import make_probe
    from training.rollout import SayAt, run_episode

    rng = np.random.default_rng([job.seed, PROBE_KINDS.index(job.kind), job.index])
    spec, task = make_probe(job.kind, rng, held_out=job.held_out)
    text = render(task.instruction, rng)
    world = _world(needs_pixels(job.solver))
    observations = world.reset(spec)
    setter = SayAt(text, task.delay_steps)
    solver = make_solver(job.solver, rng)
    max_steps = task.deadline_step + 2  # the task itself declares the episode lost at its deadline

    def judge(scene):
        verdict = task.check(scene)
        return verdict.done, verdict.success, verdict.reason

    outcome = run_episode(
        world, {"setter": setter, "solver": solver}, max_steps, judge, observations=observations
    )
    answer = next((t for _, who, t in outcome.transcript if who == "solver"), "")
    return ProbeResult(
        job.kind, job.index, bool(outcome.success), outcome.steps, outcome.reason, text, answer
    )


def run_probes(
    solver: str,
    episodes: int,
    seed: int,
    workers: int | None = None,
    kinds: Iterable[str] = PROBE_KINDS,
    progress=True,
    held_out: tuple[str, str] | None = None,
) -> list[ProbeResult]:
    """Plays `episodes` episodes of each probe kind over `workers` processes and returns the results."""
    kinds = tuple(kinds)
    for kind in kinds:
        if kind not in PROBE_KINDS:
            raise ValueError(f"probe kind {kind!r}; allowed: {PROBE_KINDS}")
    if held_out is not None:
        from sim.tasks import HELD_OUT_KINDS

        kinds = tuple(k for k in kinds if k in HELD_OUT_KINDS)
        if not kinds:
            raise ValueError(f"--held-out applies to {sorted(HELD_OUT_KINDS)}; none of those were asked for")
    if episodes < 1:
        raise ValueError(f"--episodes {episodes}; need at least 1")
    make_solver(solver, np.random.default_rng(0))  # fail fast, before any process starts
    jobs = [ProbeJob(kind, i, seed, solver, held_out) for i in range(episodes) for kind in kinds]
    workers = max(1, min(workers or os.cpu_count() or 1, len(jobs)))
    bar = _progress(len(jobs), progress)
    results = []
    if workers == 1:
        for job in jobs:
            results.append(play_probe(job))
            bar.update()
    else:
        import multiprocessing as mp

        # spawn: each worker makes its own GL context; a forked EGL context is not safe to share.
        with mp.get_context("spawn").Pool(workers, initializer=_limit_threads) as pool:
            for result in pool.imap_unordered(play_probe, jobs, chunksize=1):
                results.append(result)
                bar.update()
    bar.close()
    return sorted(results, key=lambda r: (PROBE_KINDS.index(r.kind), r.index))


def _limit_threads() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("LP_NUM_THREADS", "1")


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="probe episodes", unit="ep", disable=not enabled, dynamic_ncols=True)


def summarise(results: list[ProbeResult], solver: str) -> dict:
    """Returns the per-task success rates with 95% intervals, as `--json` prints them."""
    out: dict = {"solver": solver, "tasks": {}}
    for kind in PROBE_KINDS:
        rows = [r for r in results if r.kind == kind]
        if not rows:
            continue
        wins = sum(r.success for r in rows)
        low, high = wilson_interval(wins, len(rows))
        out["tasks"][kind] = {
            "success": round(wins / len(rows), 4),
            "ci95_low": round(low, 4),
            "ci95_high": round(high, 4),
            "episodes": len(rows),
            "mean_steps": float(np.mean([r.steps for r in rows])),
        }
    return out


def markdown_table(summary: dict) -> str:
    """Returns the results as a Markdown table beside the paper's rows."""
    from sim.catalogue import paper_probe_scores

    header = "| agent | " + " | ".join(PROBE_KINDS) + " |\n|---|" + "---|" * len(PROBE_KINDS) + "\n"
    ours = summary["tasks"]
    cells = [
        f"{ours[k]['success']:.2f} [{ours[k]['ci95_low']:.2f}, {ours[k]['ci95_high']:.2f}]"
        if k in ours
        else "-"
        for k in PROBE_KINDS
    ]
    lines = [f"| **{summary['solver']} (ours)** | " + " | ".join(cells) + " |"]
    for row, scores in paper_probe_scores().items():
        lines.append(f"| {row} (paper) | " + " | ".join(f"{scores[k]:.2f}" for k in PROBE_KINDS) + " |")
    return header + "\n".join(lines) + "\n"
