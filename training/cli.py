"""`playroom generate`, `playroom eval probes` and `compare`, `playroom bench generate` and `bench probes`."""

from __future__ import annotations

import argparse
import json
import sys


def register_cli(sub, bench) -> None:
    """Adds the data-generation and evaluation subcommands to the `playroom` parser."""
    gen = sub.add_parser("generate", help="play scripted language games and record them as demonstrations")
    gen.add_argument("--episodes", type=int, required=True)
    gen.add_argument("--out", required=True, help="directory for the sessions (re-running resumes)")
    gen.add_argument("--prompts", nargs="*", default=None, help="restrict to these prompts (e.g. lift go)")
    gen.add_argument("--workers", type=int, default=1)
    gen.add_argument("--seed", type=int, default=0)
    gen.add_argument("--max-seconds", type=float, default=120.0, help="episode limit (paper: 120 s)")
    gen.add_argument(
        "--type",
        default="human-demonstration",
        help="annotation episode type: human-demonstration, solver-offline, setter-offline, joint-offline",
    )
    gen.add_argument("--policy", default="scripted", help="the agent: scripted, random, idle, default or DIR")
    gen.add_argument("--setter-policy", default=None, help="the agent setter (default: --policy)")
    gen.add_argument("--replay", default=None, help="solver-offline: sessions whose setters are replayed")
    gen.add_argument("--stop-at-verdict", action="store_true", help="end offline episodes at the verdict")
    gen.add_argument(
        "--answers",
        default="word",
        help="how the scripted solver words its answers: word (the answer word alone; the default) or "
        "phrase ('it is red', 'there are three', or the word; the same episodes otherwise; sets made "
        "before this option)",
    )
    gen.add_argument(
        "--fetch",
        default="walk-then-aim",
        help="how the scripted solver gets an object to pick up: walk-then-aim (to ~0.8 m looking ahead, then "
        "aim; the default, as every set before this option) or watch (the object kept in view, grabbed on "
        "sight)",
    )
    gen.set_defaults(handler=_generate)

    ev = sub.add_parser("eval", help="evaluate agents")
    ev_sub = ev.add_subparsers(dest="eval_command", metavar="WHAT")
    ev.set_defaults(handler=lambda args: ev.print_help() or 2)
    probes = ev_sub.add_parser("probes", help="the paper's six scripted probe tasks")
    probes.add_argument(
        "--solver", default="scripted", help="scripted, random, default, or a checkpoint path"
    )
    probes.add_argument("--episodes", type=int, default=20, help="episodes per task")
    probes.add_argument("--seed", type=int, default=0)
    probes.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    probes.add_argument(
        "--batch",
        type=int,
        default=None,
        help="episodes a worker plays side by side, a trained solver batched over them (default: 8)",
    )
    probes.add_argument(
        "--tasks", nargs="*", default=None, help="subset of colour existence count go lift position"
    )
    probes.add_argument(
        "--held-out",
        default=None,
        metavar="COLOUR:TYPE",
        help="colour-object generalisation variant, e.g. 'orange:rubber duck' (lift, colour, position, go)",
    )
    probes.add_argument(
        "--wording",
        choices=("fixed", "varied"),  # `training.probe_eval.WORDINGS`, not imported: the parser stays light
        default="fixed",
        help="the setter's words: the paper's one sentence per probe ('lift a duck', default) or a "
        "paraphrase per episode (the same rooms and tasks either way)",
    )
    probes.add_argument("--json", action="store_true", help="print one JSON object only")
    probes.set_defaults(handler=_eval_probes)
    compare = ev_sub.add_parser(
        "compare", help="two solvers' probe runs (`eval probes --json`), paired episode by episode"
    )
    compare.add_argument("a", help="the baseline's `playroom eval probes --json` output")
    compare.add_argument("b", help="the other solver's, same --seed")
    compare.add_argument(
        "--pair",
        nargs=2,
        action="append",
        default=[],
        metavar=("A", "B"),
        help="the same two solvers' results of another probe seed, pooled with the first pair (repeatable)",
    )
    compare.add_argument("--resamples", type=int, default=10_000, help="bootstrap resamples of the interval")
    compare.add_argument("--seed", type=int, default=0, help="the bootstrap's seed")
    compare.add_argument("--json", action="store_true", help="print one JSON object only")
    compare.set_defaults(handler=_eval_compare)
    setter = ev_sub.add_parser("setter", help="automated setter metrics of recorded episodes")
    setter.add_argument("dir", help="a session directory or a directory of sessions")
    setter.add_argument("--json", action="store_true", help="print one JSON object only")
    setter.set_defaults(handler=_eval_setter)
    from training.evaluation.cli import register_eval_cli  # stdlib-only module: the parser stays light

    register_eval_cli(ev_sub)
    from training.rl.cli import register_counterfactual_cli  # stdlib-only module too

    register_counterfactual_cli(ev_sub)

    train = sub.add_parser("train", help="behavioural cloning of the paper's agent on recorded episodes")
    train.add_argument(
        "config",
        nargs="?",
        help="training config YAML: configs/train/*.yaml, or an overlay in configs/experiments/",
    )
    train.add_argument("--resume", metavar="RUN_DIR", help="continue this run directory bit-identically")
    train.add_argument("--steps", type=int, help="stop at this step instead of the config's")
    train.add_argument(
        "--time-budget",
        type=float,
        metavar="SECONDS",
        help="stop after this many seconds of training in all, counting those before a resume (0: none), "
        "instead of the config's time_budget_s",
    )
    train.add_argument("--ray-address", help="GAIL configs (kind: gail): a Ray cluster (default: local Ray)")
    train.set_defaults(handler=_train)

    bt = bench.add_parser("train", help="agent training and inference speed per preset")
    bt.add_argument("--quick", action="store_true", help="fewer timed steps (finishes in under 60 s)")
    bt.add_argument("--json", action="store_true", help="print one JSON object only")
    bt.set_defaults(handler=_bench_train)

    bp = bench.add_parser("probes", help="probe evaluation of a trained solver: one at a time vs batched")
    bp.add_argument("--quick", action="store_true", help="8 episodes instead of 24")
    bp.add_argument("--solver", default="default", help="default or a checkpoint directory")
    bp.add_argument(
        "--wording",
        choices=("fixed", "varied"),
        default="fixed",
        help="the probes' wording (as in eval probes)",
    )
    bp.add_argument("--json", action="store_true", help="print one JSON object only")
    bp.set_defaults(handler=_bench_probes)

    b = bench.add_parser("generate", help="demonstration generation throughput")
    b.add_argument("--quick", action="store_true")
    b.add_argument("--json", action="store_true")
    b.set_defaults(handler=_bench)


def _generate(args: argparse.Namespace) -> int:
    from training.generate import GenerateConfig, RunMismatch, generate

    try:
        config = GenerateConfig(
            out=args.out,
            episodes=args.episodes,
            seed=args.seed,
            prompts=tuple(args.prompts) if args.prompts else None,
            workers=args.workers,
            max_seconds=args.max_seconds,
            episode_type=args.type,
            policy=args.policy,
            setter_policy=args.setter_policy,
            replay=args.replay,
            stop_at_verdict=args.stop_at_verdict,
            answer_form=args.answers,
            fetch=args.fetch,
        )
    except ValueError as exc:
        print(f"playroom generate: {exc}", file=sys.stderr)
        return 2
    try:
        results = generate(config)
    except RunMismatch as exc:
        print(f"playroom generate: {exc}", file=sys.stderr)
        return 2
    wins = sum(bool(r["success"]) for r in results)
    print(
        f"played {len(results)} episodes into {args.out} ({wins} judged successful); finished ones were skipped"
    )
    return 0


def _eval_probes(args: argparse.Namespace) -> int:
    from training.probe_eval import (
        BATCH,
        PROBE_KINDS,
        ProbeWorkerLost,
        markdown_table,
        probe_json,
        run_probes,
        summarise,
    )
    from training.probe_funnel import funnel_table

    kinds = tuple(args.tasks) if args.tasks else PROBE_KINDS
    held_out = None
    if args.held_out:
        colour, sep, type_ = args.held_out.partition(":")
        if not sep:
            print(
                "playroom eval probes: --held-out takes COLOUR:TYPE, e.g. 'orange:rubber duck'",
                file=sys.stderr,
            )
            return 2
        held_out = (colour.strip(), type_.strip())
    try:
        results = run_probes(
            args.solver,
            args.episodes,
            args.seed,
            args.workers,
            kinds,
            progress=True,  # on stderr: with --json, stdout still holds one JSON object only
            held_out=held_out,
            batch=BATCH if args.batch is None else args.batch,
            wording=args.wording,
        )
    except ValueError as exc:
        print(f"playroom eval probes: {exc}", file=sys.stderr)
        return 2
    except ProbeWorkerLost as exc:
        print(f"playroom eval probes: {exc}", file=sys.stderr)
        return 1
    if args.json:
        batch = BATCH if args.batch is None else args.batch
        json.dump(
            probe_json(results, args.solver, args.seed, held_out, batch, wording=args.wording), sys.stdout
        )
        print()
    else:
        summary = summarise(results, args.solver, args.wording)
        print(markdown_table(summary))
        print("Where the episodes stopped (`training.probe_funnel`):\n")
        print(funnel_table(summary["tasks"]))
    return 0


def _eval_compare(args: argparse.Namespace) -> int:
    from training.probe_eval import compare_probes, comparison_table

    sides: tuple[list, list] = ([], [])
    for pair in [(args.a, args.b), *args.pair]:
        for side, path in zip(sides, pair, strict=True):
            try:
                with open(path, encoding="utf-8") as f:
                    side.append(json.load(f))
            except (OSError, json.JSONDecodeError) as exc:
                print(f"playroom eval compare: {path}: not a readable JSON file ({exc})", file=sys.stderr)
                return 2
    try:
        comparison = compare_probes(*sides, resamples=args.resamples, seed=args.seed)
    except ValueError as exc:
        print(f"playroom eval compare: {exc}", file=sys.stderr)
        return 2
    if args.json:
        json.dump(comparison, sys.stdout)
        print()
    else:
        print(comparison_table(comparison))
    return 0


def _eval_setter(args: argparse.Namespace) -> int:
    from pathlib import Path

    from training.setter_metrics import setter_metrics_of_dir

    if not Path(args.dir).is_dir():
        print(f"playroom eval setter: {args.dir}: not a directory of recorded sessions", file=sys.stderr)
        return 2
    return _print_result(setter_metrics_of_dir(args.dir), args.json)


def _bench(args: argparse.Namespace) -> int:
    from training.generate import bench

    return _print_result(bench(quick=args.quick), args.json)


def _train(args: argparse.Namespace) -> int:
    from training.rl.cli import is_gail, train_gail

    if is_gail(args):  # a `kind: gail` config or run: interactive training on Ray
        return train_gail(args)
    from training.agent.trainer import main

    argv = ([args.config] if args.config else []) + (["--resume", args.resume] if args.resume else [])
    argv += ["--steps", str(args.steps)] if args.steps else []
    argv += ["--time-budget", str(args.time_budget)] if args.time_budget is not None else []
    return main(argv)


def _bench_train(args: argparse.Namespace) -> int:
    from training.agent.bench import run
    from training.rl.bench import run as run_interactive

    return _print_result(run(quick=args.quick) | run_interactive(quick=args.quick), args.json)


def _bench_probes(args: argparse.Namespace) -> int:
    from training.probe_eval import bench_probes

    try:
        result = bench_probes(quick=args.quick, solver=args.solver, wording=args.wording)
        return _print_result(result, args.json)
    except ValueError as exc:
        print(f"playroom bench probes: {exc}", file=sys.stderr)
        return 2


def _print_result(result: dict, as_json: bool) -> int:
    """Prints a benchmark's numbers as one JSON object or as aligned lines; returns the exit status."""
    if as_json:
        json.dump(result, sys.stdout)
        print()
    else:
        for key, value in result.items():
            print(f"{key:28s} {value}")
    return 0
