"""Generate on every core, then train (on the GPU where torch sees one), inside one fixed time budget; writes a
policy directory that plays, probes and bundles like the bundled one (issue 25, "A GPU where there is one").

    python tools/budget_recipe.py --minutes 60 --out runs/budget [--generate-share 0.3] [--seed 61] \
        [--config configs/train/bundled_small_ba.yaml] [--set batch_size=64 --set lr=6e-4] \
        [--probe-seeds 1 2] [--probe-episodes 20]

The budget is wall-clock seconds of generating plus seconds of training (`TrainConfig.time_budget_s`, what
the trainer counts); the unroll cache built between the two and the probes after them come on top, and
`OUT/budget.json` records each. Phases:

1. **Generate** (`--generate-share` of the budget): rounds of one 25-episode session per core (`playroom
   generate --workers CORES --seed SEED`, the six probe games, one-word answers), while the time left for
   generating holds another round as long as the last one took. Episodes are a pure function of the seed and
   their index, so a machine with more cores plays the same episodes, just more of them in the same time.
2. **Train** the recipe (`--config`, overlaid with `--set KEY=VALUE`: YAML values, e.g. a larger batch for a
   GPU) from its own initialisation on every finished session, `precision: auto` (bf16 where native) and
   `device` as the recipe says (`auto`: CUDA when torch sees one), until the rest of the budget is spent.
3. **Probe** the last checkpoint (`playroom eval probes --solver ... --seed S`, fixed wording), then copy it
   with its provenance and probes to `OUT/policy` (`tools/bundle_policy.py --dest`): `playroom play --policy
   OUT/policy` plays it, and `tools/bundle_policy.py OUT/run/checkpoints/step_N --probes OUT/probes_s1.json`
   makes it the bundled solver.

Every phase resumes: a call that finds OUT holding a finished phase goes on with the next, a generation
round re-runs skipping finished episodes, and training resumes from its last checkpoint with the seconds it
already trained counted against the budget. The seconds a phase spent before an interruption are in
`budget.json`; generating time lost to an interruption is not counted again.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import yaml
from toolslib import PROBE_KINDS, PROBE_PROMPTS, ROOT, SESSION_EPISODES, probe_into
from toolslib import bin_path as _bin
from toolslib import run_command as _run

MAX_STEPS = 10_000_000
"""The step count given to the trainer: the time budget ends the run long before."""
STATE = "budget.json"


def _load(out: Path) -> dict:
    path = out / STATE
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def _save(out: Path, state: dict) -> None:
    partial = out / (STATE + ".tmp")
    partial.write_text(json.dumps(state, indent=1) + "\n", encoding="utf-8")
    partial.replace(out / STATE)


def parse_sets(pairs: list[str]) -> dict:
    """`KEY=VALUE` pairs (VALUE parsed as YAML) as a dict; raises SystemExit naming a malformed pair."""
    values = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise SystemExit(f"--set {pair!r}: need KEY=VALUE (e.g. --set batch_size=64)")
        values[key.strip()] = yaml.safe_load(value)
    reserved = sorted(set(values) & {"data", "out", "steps", "time_budget_s", "base"})
    if reserved:
        raise SystemExit(f"--set {reserved}: set by this tool (the data, run directory, steps and budget)")
    return values


def rounds_to_play(elapsed: float, share_s: float, last_round_s: float | None) -> bool:
    """Whether another generation round starts: always the first, then while the generating time left
    holds one more round as long as the last one took."""
    if last_round_s is None:
        return True
    return elapsed + last_round_s <= share_s


def generate(args: argparse.Namespace, out: Path, state: dict) -> int:
    """Plays rounds until the generating share is spent; returns the episodes generated."""
    clock = time.monotonic
    gen = state.setdefault("generate", {"spent_s": 0.0, "episodes": 0, "rounds": []})
    if gen.get("done"):
        return gen["episodes"]
    cores = os.cpu_count() or 1
    share_s = args.minutes * 60.0 * args.generate_share
    last = gen["rounds"][-1]["seconds"] if gen["rounds"] else None
    while rounds_to_play(gen["spent_s"], share_s, last):
        target = gen["episodes"] + cores * SESSION_EPISODES
        began = clock()
        _run(
            [_bin("playroom"), "generate", "--episodes", str(target), "--out", str(out / "demos")]
            + [
                "--workers",
                str(cores),
                "--seed",
                str(args.seed),
                "--answers",
                "word",
                "--prompts",
                *PROBE_PROMPTS,
            ]
        )
        last = clock() - began
        gen["spent_s"] += last
        gen["episodes"] = target
        gen["rounds"].append({"episodes": target, "seconds": round(last, 2), "workers": cores})
        _save(out, state)
    gen["done"] = True
    _save(out, state)
    return gen["episodes"]


def train_budget_s(args: argparse.Namespace, state: dict) -> float:
    """The training seconds left of the budget once generating spent its part (at least a minute)."""
    return max(60.0, args.minutes * 60.0 - state["generate"]["spent_s"])


def train(args: argparse.Namespace, out: Path, state: dict, episodes: int) -> Path:
    """Trains (or resumes) the recipe on the generated sessions; returns the last checkpoint."""
    clock = time.monotonic
    run_dir = out / "run"
    record = state.setdefault("train", {"wall_s": 0.0})
    checkpoints = run_dir / "checkpoints"
    if not record.get("done"):
        budget = train_budget_s(args, state)
        env = {**os.environ, "OMP_NUM_THREADS": str(os.cpu_count() or 1)}
        began = clock()
        if (checkpoints / "last").is_file():
            trained = _trained_s(checkpoints)
            if trained < budget:
                _run([_bin("playroom"), "train", "--resume", str(run_dir)], env=env)
        else:
            overlay = {
                "base": str(Path(args.config).resolve()),
                **parse_sets(args.set),
                "data": [
                    str(out / "demos" / f"session-{i:04d}") for i in range(episodes // SESSION_EPISODES)
                ],
                "validation_data": [],
                "eval_every": 0,
                "out": str(run_dir),
                "steps": MAX_STEPS,
                "time_budget_s": budget,
                "unroll_cache": True,
                "precision": "auto",
            }
            (out / "train.yaml").write_text(yaml.safe_dump(overlay, sort_keys=False), encoding="utf-8")
            _run([_bin("playroom"), "train", str(out / "train.yaml")], env=env)
        record["wall_s"] += clock() - began
        record.update(done=True, budget_s=round(budget, 2), trained_s=round(_trained_s(checkpoints), 2))
        _save(out, state)
    return checkpoints / (checkpoints / "last").read_text().strip()


def _trained_s(checkpoints: Path) -> float:
    from training.agent.trainer import trainer_seconds

    last = checkpoints / (checkpoints / "last").read_text().strip()
    return trainer_seconds(json.loads((last / "trainer.json").read_text(encoding="utf-8")))


def probe_and_bundle(args: argparse.Namespace, out: Path, state: dict, checkpoint: Path) -> None:
    """Probes the checkpoint on each probe seed (a probe file already written is kept) and copies it, with
    its provenance and the first seed's probes, to OUT/policy."""
    for seed in args.probe_seeds:
        probe_into(_run, checkpoint, seed, args.probe_episodes, out / f"probes_s{seed}.json")
    bundle = [
        sys.executable,
        str(ROOT / "tools" / "bundle_policy.py"),
        str(checkpoint),
        "--dest",
        str(out / "policy"),
    ]
    if args.probe_seeds:
        bundle += ["--probes", str(out / f"probes_s{args.probe_seeds[0]}.json")]
    _run(bundle)
    trainer = json.loads((checkpoint / "trainer.json").read_text(encoding="utf-8"))
    saved = json.loads((out / "run" / "train_config.json").read_text(encoding="utf-8"))["train"]
    steps = int(trainer["step"])
    state["result"] = {
        "checkpoint": str(checkpoint),
        "steps": steps,
        "frames": steps * int(saved["batch_size"]) * int(saved["unroll"]),
        "precision": trainer.get("precision"),
        "device": saved.get("device"),
        "probes": {str(seed): _rates(out / f"probes_s{seed}.json") for seed in args.probe_seeds},
    }
    _save(out, state)


def _rates(path: Path) -> dict:
    result = json.loads(path.read_text(encoding="utf-8"))
    return {k: result[k]["success"] for k in PROBE_KINDS if k in result}


def run(args: argparse.Namespace) -> dict:
    if args.minutes <= 0:
        raise SystemExit(f"--minutes {args.minutes}: need a positive budget")
    if not 0.0 < args.generate_share < 1.0:
        raise SystemExit(f"--generate-share {args.generate_share}: need a fraction in (0, 1)")
    parse_sets(args.set)  # refuse a malformed --set before generating for an hour
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    state = _load(out)
    asked = {"minutes": args.minutes, "generate_share": args.generate_share, "seed": args.seed}
    if state.get("asked", asked) != asked:
        raise SystemExit(
            f"{out}: holds a run of {state['asked']}; this call asks {asked} (use another --out)"
        )
    state["asked"] = asked
    state["cores"] = os.cpu_count() or 1
    _save(out, state)
    episodes = generate(args, out, state)
    checkpoint = train(args, out, state, episodes)
    probe_and_bundle(args, out, state, checkpoint)
    print(json.dumps(state))
    return state


def parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, required=True, help="generating + training budget")
    parser.add_argument("--out", required=True)
    parser.add_argument("--generate-share", type=float, default=0.3, help="the budget's share for generating")
    parser.add_argument("--seed", type=int, default=61, help="the demonstrations' generate seed")
    parser.add_argument("--config", default=str(ROOT / "configs/train/bundled_small_ba.yaml"))
    parser.add_argument("--set", action="append", default=[], help="KEY=VALUE over the recipe (YAML value)")
    parser.add_argument("--probe-seeds", type=int, nargs="*", default=[1, 2])
    parser.add_argument("--probe-episodes", type=int, default=20, help="probe episodes per task and seed")
    return parser


def main(argv: list[str] | None = None) -> int:
    run(parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
