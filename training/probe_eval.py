"""`playroom eval probes`: the paper's six scripted probe tasks, run headless in parallel over cores.

Each episode: a probe room and task from `sim.tasks.make_probe`, a setter that says the instruction after
the task's random delay, the solver under test, and the task's check as judge. The instruction is the
paper's fixed wording ("lift a duck", `sim.phrasing.fixed_wording`) or, with `wording="varied"`, a
paraphrase drawn from the templates (`sim.phrasing.render`). Success rates get Wilson 95% intervals and
sit beside the paper's rows (section "Scripted Probe Tasks"); `training.probe_funnel` says where each
failed episode stopped.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from sim.players import Player
    from training.probe_funnel import ProbeFunnel
    from training.rollout import EpisodeRun

PROBE_KINDS = ("colour", "existence", "count", "go", "lift", "position")
"""The paper's six probe tasks, in the paper's column order."""
SOLVERS = ("scripted", "random", "default")
"""Solver names `--solver` accepts besides a checkpoint path."""
WORDINGS = ("fixed", "varied")
"""`--wording`: the paper's one sentence per probe (its table is measured so), or a paraphrase per episode."""


def check_wording(wording: str) -> None:
    """Raises ValueError naming the allowed wordings unless `wording` is one."""
    if wording not in WORDINGS:
        raise ValueError(f"--wording {wording!r}; allowed: {', '.join(WORDINGS)}")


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
    wording: str = "fixed"
    """One of WORDINGS: the same room and task either way, only the setter's words differ."""

    def __post_init__(self) -> None:
        check_wording(self.wording)


@dataclass(frozen=True)
class ProbeResult:
    """How one probe episode went."""

    kind: str
    """One of PROBE_KINDS."""
    index: int
    """Episode number within its kind."""
    success: bool
    """The task's verdict."""
    steps: int
    """Observation steps played."""
    reason: str
    """How the episode ended (`recordings.protocol.END_REASONS`)."""
    instruction: str
    """The words the setter said."""
    answer: str
    """The solver's first utterance after the instruction, which is what a question is judged by ("" if
    none)."""
    stage: str | None = None
    """Where the episode stopped, one of `training.probe_funnel.STAGES[kind]` (None: not tracked)."""
    saw_referent: bool | None = None
    """Whether the solver ever saw the X after the instruction (None where that cannot be told:
    landmarks, or no X in the room)."""
    aim: dict | None = None
    """Lift / Position: how the solver aimed while near an X (`training.probe_funnel.ProbeFunnel.aim`; None
    where it never came near one or the task has no grab)."""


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
        from sim.players import RandomPlayer

        return RandomPlayer(rng)
    if name == "default" or os.path.isdir(name):
        from training.policies import load_policy, policy_dir
        from training.rl.action_repeat import at_trained_rate

        # A checkpoint trained to hold each action n steps (a GAIL agent's 15 Hz) is played so.
        return at_trained_rate(load_policy(name, seed=int(rng.integers(2**31 - 1))), policy_dir(name))
    raise ValueError(f"--solver {name!r}; allowed: {', '.join(SOLVERS)} or a checkpoint directory")


def needs_pixels(name: str) -> bool:
    """Returns whether a solver reads the first-person image (trained policies do; scripted ones do not)."""
    return name not in ("scripted", "random")


PLAY_ORDER = ("lift", "position", "go", "colour", "existence", "count")
"""The order `run_probes` plays the kinds in (results come back in PROBE_KINDS order)."""
BATCH = 8
"""Probe episodes a worker plays side by side when the solver is a trained policy (`--batch`): one batched
forward serves them all (batch-1 inference was ~78% of a probe step; measured in `bench_probes`)."""

_WORLDS: dict[bool, list] = {}


def _world(pixels: bool, slot: int = 0):
    """Returns this process's `slot`-th world (worlds are reused across episodes: a renderer costs ~90 ms)."""
    worlds = _WORLDS.setdefault(pixels, [])
    while len(worlds) <= slot:
        from sim import Playroom, SimConfig

        # Scripted and random solvers read no pixels: rendering nothing makes their episodes ~3x faster.
        worlds.append(Playroom(SimConfig(rendered_roles=("solver",) if pixels else ())))
    return worlds[slot]


@dataclass
class _Episode:
    """A probe episode under way: its job, run, players, instruction and funnel."""

    job: ProbeJob
    run: EpisodeRun
    setter: Player
    solver: Player
    text: str
    funnel: ProbeFunnel

    def result(self) -> ProbeResult:
        outcome = self.run.outcome()
        job, success = self.job, bool(outcome.success)
        return ProbeResult(
            job.kind,
            job.index,
            success,
            outcome.steps,
            outcome.reason,
            self.text,
            self.funnel.answer,
            self.funnel.stage(success),
            self.funnel.saw_referent,
            self.funnel.aim,
        )


def _start(job: ProbeJob, slot: int = 0) -> _Episode:
    """Sets up a job's episode in this process's `slot`-th world (deterministic in the job)."""
    from sim.phrasing import fixed_wording, render
    from sim.players import SayAt
    from sim.tasks import make_probe
    from training.probe_funnel import ProbeFunnel
    from training.rollout import EpisodeRun

    rng = np.random.default_rng([job.seed, PROBE_KINDS.index(job.kind), job.index])
    spec, task = make_probe(job.kind, rng, held_out=job.held_out)
    # The paraphrase is drawn in both wordings and dropped in the fixed one, so the generator reaches the
    # solver in the same state: episode (seed, kind, index) is the same room, task and solver seed in both
    # wordings (they pair in `compare_probes` but for the words), and "varied" is the wording of old runs.
    text = render(task.instruction, rng)
    if job.wording == "fixed":
        text = fixed_wording(task.instruction)
    world = _world(needs_pixels(job.solver), slot)
    observations = world.reset(spec)
    solver = make_solver(job.solver, rng)
    max_steps = task.deadline_step + 2  # the task itself declares the episode lost at its deadline
    funnel = ProbeFunnel(task)

    def judge(scene):
        # The funnel rides on the judge, which `observe` calls on every observed step (the last included)
        # with the scene of `run.observations` (`run` is bound below, before the first call).
        funnel.update(scene, run.observations["solver"])
        verdict = task.check(scene)
        return verdict.done, verdict.success, verdict.reason

    run = EpisodeRun(world, max_steps, judge, observations=observations)
    return _Episode(job, run, SayAt(text, task.delay_steps), solver, text, funnel)


def play_probe(job: ProbeJob) -> ProbeResult:
    """Plays one probe episode and returns its result (deterministic in the job)."""
    episode = _start(job)
    episode.run.play({"setter": episode.setter, "solver": episode.solver})
    return episode.result()


def play_probes(jobs: Sequence[ProbeJob], batch: int = BATCH, on_result=None) -> list[ProbeResult]:
    """Plays jobs in this process, `batch` episodes side by side, and returns their results in job order.

    A trained solver steps every live episode in one batched forward (`training.agent.policy.act_batch`);
    a finished episode's world takes the next job at once, so the batch stays full. Each episode samples
    from its own generator, so its result is the one `play_probe` gives up to the float error of a batched
    forward (a sample flips only where a draw falls within it of a category boundary; measured:
    docs/experiments/bundled-policy.md). Other solvers play one episode at a time. `on_result` is called
    with each result as it comes.
    """
    if batch < 1:
        raise ValueError(f"--batch {batch}; need at least 1")
    if batch == 1 or not jobs or not needs_pixels(jobs[0].solver):
        results = []
        for job in jobs:
            results.append(play_probe(job))
            if on_result is not None:
                on_result(results[-1])
        return results
    from training.rl.action_repeat import act_players  # act_batch, for agents that hold their actions too

    waiting = list(reversed(jobs))
    free = list(reversed(range(batch)))
    live: list[tuple[int, _Episode]] = []
    done: list[ProbeResult] = []
    while waiting or live:
        while waiting and free:
            slot = free.pop()
            live.append((slot, _start(waiting.pop(), slot)))
        going = []
        for slot, episode in live:
            if episode.run.observe():
                going.append((slot, episode))
                continue
            done.append(episode.result())
            free.append(slot)
            if on_result is not None:
                on_result(done[-1])
        live = going
        if not live:
            continue
        solver_actions = act_players(
            [episode.solver for _, episode in live],
            [episode.run.observations["solver"] for _, episode in live],
        )
        for (_, episode), action in zip(live, solver_actions, strict=True):
            run = episode.run
            run.step({"setter": episode.setter.act(run.observations["setter"], run.scene), "solver": action})
    by_job = {(r.kind, r.index): r for r in done}
    return [by_job[(job.kind, job.index)] for job in jobs]


def run_probes(
    solver: str,
    episodes: int,
    seed: int,
    workers: int | None = None,
    kinds: Iterable[str] = PROBE_KINDS,
    progress=True,
    held_out: tuple[str, str] | None = None,
    batch: int = BATCH,
    wording: str = "fixed",
) -> list[ProbeResult]:
    """Plays `episodes` episodes of each probe kind over `workers` processes and returns the results.

    Each worker plays every `workers`-th job, `batch` at a time (`play_probes`): the same arguments give
    the same results; another `workers` or `batch` regroups the batches (see `play_probes`). `wording` is
    one of WORDINGS (the setter's words; the rooms and tasks are the same in both).
    """
    check_wording(wording)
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
    if batch < 1:
        raise ValueError(f"--batch {batch}; need at least 1")
    make_solver(solver, np.random.default_rng(0))  # fail fast, before any process starts
    jobs = [ProbeJob(kind, i, seed, solver, held_out, wording) for i in range(episodes) for kind in kinds]
    # Longest first: motor tasks a solver fails run to their ~2 min deadline, questions end at the answer;
    # starting the long ones first keeps the batches full until the end.
    jobs.sort(key=lambda job: (PLAY_ORDER.index(job.kind), job.index))
    workers = max(1, min(workers or os.cpu_count() or 1, len(jobs)))
    bar = _progress(len(jobs), progress)
    if workers == 1:
        results = play_probes(jobs, batch, on_result=lambda _: bar.update())
    else:
        import multiprocessing as mp
        import queue
        from concurrent.futures import ProcessPoolExecutor
        from concurrent.futures.process import BrokenProcessPool

        # spawn: each worker makes its own GL context; a forked EGL context is not safe to share. An
        # executor, not a Pool: a worker that dies (killed, out of memory, a crash in native code) breaks
        # it and its share raises BrokenProcessPool, where a Pool would replace the worker, lose its share
        # and wait for it forever.
        context = mp.get_context("spawn")
        finished = context.Queue()
        results = []
        with ProcessPoolExecutor(
            workers, mp_context=context, initializer=_init_worker, initargs=(finished,)
        ) as pool:
            shares = [pool.submit(_play_share, jobs[w::workers], batch) for w in range(workers)]
            while not all(share.done() for share in shares):
                try:
                    finished.get(timeout=0.5)
                    bar.update()
                except queue.Empty:
                    pass
            for share in shares:
                try:
                    results.extend(share.result())  # re-raises a worker's exception
                except BrokenProcessPool:
                    raise ProbeWorkerLost(
                        f"a probe worker process died before finishing its share ({len(results)} of "
                        f"{len(jobs)} episodes were in); nothing was written: run the probes again"
                    ) from None
        bar.update(len(results) - bar.n)  # the last few results' notes may still be in the queue
    bar.close()
    return sorted(results, key=lambda r: (PROBE_KINDS.index(r.kind), r.index))


class ProbeWorkerLost(RuntimeError):
    """A probe worker process died (killed, out of memory, a crash in native code) before its share was in."""


_FINISHED = None


def _init_worker(finished) -> None:
    global _FINISHED
    _FINISHED = finished
    _limit_threads()


def _play_share(jobs: list[ProbeJob], batch: int) -> list[ProbeResult]:
    return play_probes(jobs, batch, on_result=lambda _: _FINISHED.put(1))


def bench_probes(
    quick: bool = False, solver: str = "default", batch: int = BATCH, seed: int = 1, wording: str = "fixed"
) -> dict:
    """Returns `playroom bench probes` numbers: one process playing the same probe episodes of a trained
    solver one at a time and `batch` side by side (the baseline measured in the same run), and how many
    of the episodes' results the two agree on."""
    import time

    import torch

    check_wording(wording)
    torch.set_num_threads(1)  # as in a probe worker (`_limit_threads`)
    per_kind = 2 if quick else 6
    kinds = ("colour", "existence", "count", "go")  # the short ones: lift and position run ~3,800 steps
    jobs = [ProbeJob(kind, i, seed, solver, wording=wording) for i in range(per_kind) for kind in kinds]
    make_solver(solver, np.random.default_rng(0))
    play_probe(jobs[0])  # loads the weights and makes the first world outside the timings
    timings = {}
    for name, size in (("alone", 1), ("batched", batch)):
        start = time.perf_counter()
        timings[name] = (play_probes(jobs, size), time.perf_counter() - start)
    (alone, alone_s), (batched, batched_s) = timings["alone"], timings["batched"]
    steps = sum(r.steps for r in alone)
    return {
        "solver": solver,
        "wording": wording,
        "episodes": len(jobs),
        "batch": batch,
        "probe_steps": steps,
        "steps_per_s_alone": round(steps / alone_s, 1),
        "steps_per_s_batched": round(sum(r.steps for r in batched) / batched_s, 1),
        "speedup": round(alone_s / batched_s, 2),
        "episodes_identical": sum(a == b for a, b in zip(alone, batched, strict=True)),
        "note": "one process, one thread; the same episodes (colour, existence, count, go) played one at "
        "a time, then `batch` side by side",
    }


def _limit_threads() -> None:
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("LP_NUM_THREADS", "1")


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="probe episodes", unit="ep", disable=not enabled, dynamic_ncols=True)


def summarise(results: list[ProbeResult], solver: str, wording: str | None = None) -> dict:
    """Returns the per-task success rates with 95% intervals, as `--json` prints them, and each task's
    "funnel" (episodes per stage, `training.probe_funnel.STAGES`) where its results carry stages, with
    "saw_referent" ({"saw": n, "episodes": m}: of the m episodes where it can be told) where some do, and
    for Lift and Position the "aim" of the episodes that came near an X (`training.probe_funnel.aim_summary`)."""
    from training.probe_funnel import aim_summary, funnel_counts

    out: dict = {"solver": solver, "tasks": {}}
    if wording is not None:
        out["wording"] = wording
    for kind in PROBE_KINDS:
        rows = [r for r in results if r.kind == kind]
        if not rows:
            continue
        wins = sum(r.success for r in rows)
        low, high = wilson_interval(wins, len(rows))
        task = out["tasks"][kind] = {
            "success": round(wins / len(rows), 4),
            "ci95_low": round(low, 4),
            "ci95_high": round(high, 4),
            "episodes": len(rows),
            "mean_steps": float(np.mean([r.steps for r in rows])),
        }
        staged = [r.stage for r in rows if r.stage is not None]
        if staged:
            task["funnel"] = funnel_counts(kind, staged)
        told = [r.saw_referent for r in rows if r.saw_referent is not None]
        if told:
            task["saw_referent"] = {"saw": sum(told), "episodes": len(told)}
        aim = aim_summary([{"aim": r.aim, "stage": r.stage} for r in rows])
        if aim is not None:
            task["aim"] = aim
    return out


def probe_json(
    results: list[ProbeResult], solver: str, seed: int, held_out, batch: int, *, wording: str
) -> dict:
    """Returns what `playroom eval probes --json` prints: per task its rate, 95% interval and funnel, the
    run's arguments (wording included), and under "outcomes" every episode's result by task (what
    `compare_probes` pairs), with its funnel "stage", "saw_referent" and "aim"."""
    check_wording(wording)
    out = summarise(results, solver)["tasks"]
    out |= {
        "solver": solver,
        "seed": seed,
        "held_out": list(held_out) if held_out else None,
        "batch": batch,
        "wording": wording,
    }
    out["outcomes"] = {
        kind: [
            {
                "index": r.index,
                "success": bool(r.success),
                "steps": r.steps,
                "reason": r.reason,
                "answer": r.answer,
                "stage": r.stage,
                "saw_referent": r.saw_referent,
                "aim": r.aim,
            }
            for r in results
            if r.kind == kind
        ]
        for kind in PROBE_KINDS
        if any(r.kind == kind for r in results)
    }
    return out


def mcnemar_p(only_a: int, only_b: int) -> float:
    """Returns the exact two-sided McNemar p-value of paired binary outcomes: the probability, were both
    solvers equally good, of discordant pairs at least this lopsided (a binomial(n, 1/2) test on them)."""
    n = only_a + only_b
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(min(only_a, only_b) + 1)) / 2**n
    return min(1.0, 2 * tail)


def compare_probes(
    a: dict | list[dict], b: dict | list[dict], resamples: int = 10_000, seed: int = 0
) -> dict:
    """Returns how solver `b` did against solver `a` on the same probe episodes (`probe_json` results).

    Probe episode (seed, kind, index) is the same room, task and instruction whatever the solver, so the
    two runs pair episode by episode: per task and over all tasks pooled, the counts of episodes only one
    solver won, the difference of success rates (b - a), the exact McNemar p-value, and a paired bootstrap
    95% interval of the difference (episodes resampled within each task and seed; seeded). Paired, the test
    sees differences that two separate 95% intervals hide. `a` and `b` may each be a list of results of
    several probe seeds, i-th with i-th (same seed, held-out variant and wording): their episodes are
    pooled, so more seeds narrow the interval. A result without "wording" was made before fixed wordings
    existed, with today's "varied" ones. ValueError names what does not pair.
    """
    runs_a, runs_b = (list(r) if isinstance(r, list | tuple) else [r] for r in (a, b))
    if not runs_a or len(runs_a) != len(runs_b):
        raise ValueError(
            f"{len(runs_a)} baseline result(s) against {len(runs_b)}: need one or more pairs, one a side each"
        )
    if resamples < 1:
        raise ValueError(f"--resamples {resamples}; need at least 1")
    # groups[kind] lists one [episodes, 2] array of (a won, b won) per pair of runs (one probe seed each).
    groups: dict[str, list[np.ndarray]] = {}
    seen: list[tuple] = []
    for number, (run_a, run_b) in enumerate(zip(runs_a, runs_b, strict=True)):
        label = "" if len(runs_a) == 1 else f"pair {number + 1}: "
        for name, run in (("first", run_a), ("second", run_b)):
            if not isinstance(run, dict) or not isinstance(run.get("outcomes"), dict):
                raise ValueError(
                    f"{label}{name} result: no per-episode 'outcomes' (written by `playroom eval probes "
                    "--json` since 2026-12-18); rerun the probes to compare"
                )
        for key in ("seed", "held_out", "wording"):
            if _arg(run_a, key) != _arg(run_b, key):
                raise ValueError(
                    f"{label}{key!r} differs ({_arg(run_a, key)!r} vs {_arg(run_b, key)!r}): "
                    "the episodes do not pair"
                )
        # Not the wording: another wording of a seed is the same rooms and tasks, not new episodes.
        episodes = (run_a.get("seed"), json.dumps(run_a.get("held_out")))
        if episodes in seen:
            raise ValueError(
                f"{label}probe seed {run_a.get('seed')!r} (held_out {run_a.get('held_out')!r}) given twice: "
                "its episodes would count twice (whatever the wording: the rooms and tasks are the same)"
            )
        seen.append(episodes)
        kinds = [k for k in PROBE_KINDS if k in run_a["outcomes"] and k in run_b["outcomes"]]
        if not kinds:
            raise ValueError(f"{label}the two results share no probe task")
        for kind in kinds:
            wins_a, wins_b = _wins(run_a, f"{label}first", kind), _wins(run_b, f"{label}second", kind)
            shared = sorted(wins_a.keys() & wins_b.keys())
            if not shared:
                raise ValueError(f"{label}task {kind!r}: the two results share no episode index")
            pair = np.array([[wins_a[i], wins_b[i]] for i in shared], dtype=np.int64)
            groups.setdefault(kind, []).append(pair)
    rng = np.random.default_rng(seed)

    def row(strata: list[np.ndarray]) -> dict:
        both = np.concatenate(strata)
        only_a = int(np.sum((both[:, 0] == 1) & (both[:, 1] == 0)))
        only_b = int(np.sum((both[:, 0] == 0) & (both[:, 1] == 1)))
        # Stratified bootstrap: each task of each seed keeps its episode count, as the probe runs did.
        diffs = np.zeros(resamples)
        for g in strata:
            picks = rng.integers(0, len(g), size=(resamples, len(g)))
            diffs += (g[:, 1] - g[:, 0])[picks].sum(axis=1)
        diffs /= len(both)
        low, high = np.quantile(diffs, [0.025, 0.975])
        return {
            "episodes": len(both),
            "success_a": round(float(both[:, 0].mean()), 4),
            "success_b": round(float(both[:, 1].mean()), 4),
            "difference": round(float((both[:, 1] - both[:, 0]).mean()), 4),
            "ci95_low": round(float(low), 4),
            "ci95_high": round(float(high), 4),
            "only_a": only_a,
            "only_b": only_b,
            "mcnemar_p": round(mcnemar_p(only_a, only_b), 4),
        }

    kinds = [k for k in PROBE_KINDS if k in groups]
    tasks = {kind: row(groups[kind]) for kind in kinds}
    seeds = [run.get("seed") for run in runs_a]
    return {
        "a": str(runs_a[0].get("solver")),
        "b": str(runs_b[0].get("solver")),
        "seed": seeds[0] if len(seeds) == 1 else seeds,
        "tasks": tasks,
        "pooled": row([g for k in kinds for g in groups[k]]),
        "note": "b - a on the same episodes; only_a / only_b: episodes one solver won and the other lost",
    }


def _arg(run: dict, key: str):
    """Returns a probe result's run argument; results from before `--wording` existed were "varied"."""
    return run.get(key, "varied") if key == "wording" else run.get(key)


def _wins(run: dict, name: str, kind: str) -> dict[int, bool]:
    """Returns a probe result's episode index -> success for one task; ValueError names a malformed entry."""
    entries = run["outcomes"][kind]
    ok = isinstance(entries, list) and all(
        isinstance(e, dict)
        and isinstance(e.get("index"), int)
        and not isinstance(e.get("index"), bool)
        and isinstance(e.get("success"), bool)
        for e in entries
    )
    if not ok:
        raise ValueError(
            f"{name} result: outcomes[{kind!r}] must be a list of {{'index': int, 'success': bool, ...}}"
        )
    return {e["index"]: e["success"] for e in entries}


def comparison_table(comparison: dict) -> str:
    """Returns a `compare_probes` result as a Markdown table."""
    lines = [
        f"b = {comparison['b']} against a = {comparison['a']} ({_seeds(comparison['seed'])}, paired episodes)",
        "",
        "| task | episodes | a | b | b - a | 95% interval | only a | only b | McNemar p |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in list(comparison["tasks"].items()) + [("**pooled**", comparison["pooled"])]:
        lines.append(
            f"| {name} | {r['episodes']} | {r['success_a']:.2f} | {r['success_b']:.2f} | {r['difference']:+.2f} | "
            f"{r['ci95_low']:+.2f} to {r['ci95_high']:+.2f} | {r['only_a']} | {r['only_b']} | {r['mcnemar_p']:.3f} |"
        )
    return "\n".join(lines) + "\n"


def _seeds(seed) -> str:
    return f"seeds {', '.join(map(str, seed))}" if isinstance(seed, list) else f"seed {seed}"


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
    wording = f", {summary['wording']} wording" if summary.get("wording") else ""
    lines = [f"| **{summary['solver']} (ours{wording})** | " + " | ".join(cells) + " |"]
    for row, scores in paper_probe_scores().items():
        lines.append(f"| {row} (paper) | " + " | ".join(f"{scores[k]:.2f}" for k in PROBE_KINDS) + " |")
    return header + "\n".join(lines) + "\n"
