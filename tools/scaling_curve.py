"""The scaling curve of a BC recipe: pooled probe success against the number of demonstrations (issue 25).

    python tools/scaling_curve.py run --demos 250 500 1000 --steps 3000 --out runs/scaling \
        [--config configs/train/bundled_small_ba.yaml] [--seed 51] [--precision auto] [--probe-seeds 1 2] \
        [--episodes 20]
    python tools/scaling_curve.py plot runs/scaling

`run` generates the largest set once (`playroom generate --seed SEED`, the six probe games, every core;
resumable: finished episodes are skipped), then for each N trains the recipe from its own initialisation on
the first N episodes (the first N/25 sessions) for the same number of steps, so every point sees the same
frames and only the data differs; a point's run resumes where an interrupted call left it and a finished
one is skipped. It plays the probes of each point's last checkpoint (fixed wording, `--probe-seeds`; a
probe file already written is kept) and writes `OUT/scaling.json` and `OUT/scaling.png`. `--frame-steps`
also probes the largest point's checkpoints at those steps (the recipe's `keep_every` milestones), for the
curve against training frames of one data size: `OUT/scaling_frames.png`, and `frames_curve` in the JSON.
`plot` redoes only the JSON and the charts from what OUT holds.

A point's pooled success is every probe episode of the six tasks over all probe seeds, with its Wilson 95%
interval. The paper's scaling figure (its section "Scaling & Transfer", appendix "Scaling Experiments")
gives its curve only as a plot; the numbers it states are the dataset sizes (548K episodes, then halves
down to 34K) and, elsewhere, the full-data B·A probe row, whose mean is drawn as the one reference point.
Training uses CUDA when torch sees one (`device: auto` in the recipes), so the same command on a GPU
machine gives the same curve faster.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import yaml
from toolslib import PROBE_KINDS, PROBE_PROMPTS, ROOT, SESSION_EPISODES, probe_into
from toolslib import bin_path as _bin
from toolslib import run_command as _run

PROMPTS, KINDS = PROBE_PROMPTS, PROBE_KINDS
PAPER_BA_ROW = {"colour": 0.43, "existence": 0.69, "count": 0.34, "go": 0.47, "lift": 0.55, "position": 0.19}
"""The paper's B·A probe row (its probe-task table), the full dataset."""
PAPER_EPISODES = {"1": 548_000, "1/2": 274_000, "1/4": 137_000, "1/8": 68_000, "1/16": 34_000}
"""The paper's dataset sizes per fraction (appendix "Scaling Experiments")."""
FRAME_PROBES = "probes_at"
"""Probe files of a point's earlier checkpoints: `probes_at00001000_s1.json` (step 1,000, probe seed 1)."""


def _point_dir(out: Path, demos: int) -> Path:
    return out / f"n{demos:06d}"


def _probe(checkpoint: Path, seed: int, episodes: int, target: Path) -> None:
    probe_into(_run, checkpoint, seed, episodes, target)


def run(args: argparse.Namespace) -> None:
    out = Path(args.out).resolve()
    bad = [n for n in args.demos if n < SESSION_EPISODES or n % SESSION_EPISODES]
    if bad:
        raise SystemExit(f"--demos {bad}: each must be a positive multiple of {SESSION_EPISODES} (a session)")
    demos_dir = out / "demos"
    workers = str(os.cpu_count() or 1)
    _run(
        [_bin("playroom"), "generate", "--episodes", str(max(args.demos)), "--out", str(demos_dir)]
        + ["--workers", workers, "--seed", str(args.seed), "--answers", args.answers, "--prompts", *PROMPTS]
    )
    env = {**os.environ, "OMP_NUM_THREADS": workers}
    for n in dict.fromkeys(args.demos):  # in the order given: `--demos 1000 250 500` trains 1000 first
        point = _point_dir(out, n)
        run_dir = point / "run"
        point.mkdir(parents=True, exist_ok=True)
        if not (run_dir / "FINISHED").is_file():
            if (run_dir / "checkpoints" / "last").is_file():
                _run([_bin("playroom"), "train", "--resume", str(run_dir)], env=env)
            else:
                sessions = [str(demos_dir / f"session-{i:04d}") for i in range(n // SESSION_EPISODES)]
                overlay = {
                    "base": str(Path(args.config).resolve()),
                    "data": sessions,
                    "validation_data": [],
                    "eval_every": 0,
                    "out": str(run_dir),
                    "steps": args.steps,
                    "unroll_cache": True,
                }
                if args.precision is not None:
                    overlay["precision"] = args.precision
                config = point / "config.yaml"
                config.write_text(yaml.safe_dump(overlay, sort_keys=False), encoding="utf-8")
                _run([_bin("playroom"), "train", str(config)], env=env)
            (run_dir / "FINISHED").touch()
        checkpoint = run_dir / "checkpoints" / (run_dir / "checkpoints" / "last").read_text().strip()
        for seed in args.probe_seeds:
            _probe(checkpoint, seed, args.episodes, point / f"probes_s{seed}.json")
    if args.frame_steps:
        point = _point_dir(out, max(args.demos))
        checkpoints = point / "run" / "checkpoints"
        missing = [s for s in args.frame_steps if not (checkpoints / f"step_{s:08d}").is_dir()]
        if missing:
            kept = sorted(int(p.name[5:]) for p in checkpoints.glob("step_*"))
            raise SystemExit(
                f"--frame-steps {missing}: no such checkpoint of {point.name} (kept: {kept}; a recipe "
                "keeps the multiples of its keep_every)"
            )
        for step in args.frame_steps:
            for seed in args.probe_seeds:
                target = point / f"{FRAME_PROBES}{step:08d}_s{seed}.json"
                _probe(checkpoints / f"step_{step:08d}", seed, args.episodes, target)
    plot(argparse.Namespace(out=str(out)))


def _pooled(paths: list[Path]) -> dict:
    """Pools the probe files' six tasks: wins, episodes, per-task rates and the Wilson 95% interval."""
    from training.probe_eval import wilson_interval

    wins = episodes = 0
    tasks: dict[str, list[int]] = {k: [0, 0] for k in KINDS}
    for path in paths:
        result = json.loads(path.read_text(encoding="utf-8"))
        for kind in KINDS:
            if kind in result:
                won = round(result[kind]["success"] * result[kind]["episodes"])
                tasks[kind][0] += won
                tasks[kind][1] += result[kind]["episodes"]
                wins, episodes = wins + won, episodes + result[kind]["episodes"]
    low, high = wilson_interval(wins, episodes)
    return {
        "pooled": round(wins / max(1, episodes), 4),
        "ci95": [round(low, 4), round(high, 4)],
        "episodes": episodes,
        "tasks": {k: round(w / n, 4) for k, (w, n) in tasks.items() if n},
    }


def summary(out: Path) -> dict:
    """Returns the curve's points from what OUT holds (points without probes are left out), and the
    frames curve of any point probed at earlier checkpoints too (`frames_curve`, by steps)."""
    points, frames_curve = [], []
    for point in sorted(out.glob("n[0-9]*")):
        probes = sorted(point.glob("probes_s*.json"))
        if not probes:
            continue
        train = json.loads((point / "run" / "train_config.json").read_text(encoding="utf-8"))["train"]
        frames_a_step = int(train["batch_size"]) * int(train["unroll"])
        last = (point / "run" / "checkpoints" / "last").read_text().strip()
        steps = int(last.split("_")[-1])
        demos = int(point.name[1:])
        pooled = _pooled(probes)
        points.append(
            {
                "demos": demos,
                "steps": steps,
                "frames": steps * frames_a_step,
                **{k: pooled[k] for k in ("pooled", "ci95", "episodes")},
                "probe_seeds": [int(p.stem.split("_s")[-1]) for p in probes],
                "tasks": pooled["tasks"],
            }
        )
        earlier: dict[int, list[Path]] = {}
        for path in sorted(point.glob(f"{FRAME_PROBES}*_s*.json")):
            earlier.setdefault(int(path.stem[len(FRAME_PROBES) :].split("_s")[0]), []).append(path)
        for at, paths in sorted(earlier.items()):
            frames_curve.append({"demos": demos, "steps": at, "frames": at * frames_a_step, **_pooled(paths)})
        if earlier:
            final = ("demos", "steps", "frames", "pooled", "ci95", "episodes", "tasks")
            frames_curve.append({k: points[-1][k] for k in final})
    paper_pooled = sum(PAPER_BA_ROW.values()) / len(PAPER_BA_ROW)
    return {
        "points": points,
        "frames_curve": frames_curve,
        "paper": {
            "B.A_full_data": {"episodes": PAPER_EPISODES["1"], "pooled": round(paper_pooled, 4)},
            "episodes_per_fraction": PAPER_EPISODES,
        },
    }


def plot(args: argparse.Namespace) -> None:
    from training.charts import scaling_chart

    out = Path(args.out)
    result = summary(out)
    (out / "scaling.json").write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    if result["points"]:
        paper = result["paper"]["B.A_full_data"]
        frames = {p["frames"] for p in result["points"]}
        each = f", {frames.pop() / 1e6:.1f}M training frames each" if len(frames) == 1 else ""
        scaling_chart(
            out / "scaling.png",
            f"pooled probe success against demonstrations{each} (fixed wording)",
            [(p["demos"], p["pooled"], *p["ci95"]) for p in result["points"]],
            {"paper B.A, 548K episodes": (paper["episodes"], paper["pooled"])},
        )
    if result["frames_curve"]:
        demos = result["frames_curve"][0]["demos"]
        scaling_chart(
            out / "scaling_frames.png",
            f"pooled probe success against training frames ({demos:,} demonstrations, fixed wording)",
            [(p["frames"], p["pooled"], *p["ci95"]) for p in result["frames_curve"]],
            x_label="training frames (log scale)",
        )
    print(json.dumps(result))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    go = commands.add_parser("run", help="generate, train each point, probe, plot (resumable)")
    go.add_argument("--demos", type=int, nargs="+", required=True, help="demonstrations per point")
    go.add_argument("--steps", type=int, required=True, help="training steps of every point")
    go.add_argument("--out", required=True)
    go.add_argument("--config", default=str(ROOT / "configs/train/bundled_small_ba.yaml"))
    go.add_argument("--seed", type=int, default=51, help="the demonstrations' generate seed")
    go.add_argument(
        "--precision",
        choices=("auto", "fp32", "bf16"),
        help="TrainConfig.precision of every point (default: the recipe's)",
    )
    go.add_argument(
        "--answers",
        choices=("phrase", "word"),
        default="phrase",
        help="the demonstrations' answer form (playroom generate --answers; phrase: the set seed 41 was)",
    )
    go.add_argument("--probe-seeds", type=int, nargs="+", default=[1, 2])
    go.add_argument(
        "--frame-steps",
        type=int,
        nargs="+",
        default=[],
        help="also probe the largest point's checkpoints at these steps (the curve against frames)",
    )
    go.add_argument("--episodes", type=int, default=20, help="probe episodes per task and seed")
    again = commands.add_parser("plot", help="scaling.json and scaling.png from a run's directory")
    again.add_argument("out")
    args = parser.parse_args(argv)
    (run if args.command == "run" else plot)(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
