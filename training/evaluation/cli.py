"""`playroom eval model generate|train|score`, `playroom eval sessions` and `playroom eval report`.

Registered by `training.cli` under `playroom eval`; module-level imports are stdlib only (the parser must
stay light), the work happens inside the handlers.
"""

from __future__ import annotations

import argparse
import json
import sys


def register_eval_cli(ev_sub) -> None:
    """Adds the evaluation-model, sessions and report subcommands to `playroom eval`."""
    model = ev_sub.add_parser("model", help="the learned evaluation model: generate data, train, score")
    model_sub = model.add_subparsers(dest="model_command", metavar="WHAT")
    model.set_defaults(handler=lambda args: model.print_help() or 2)

    gen = model_sub.add_parser("generate", help="play labelled probe and language-game episodes as examples")
    gen.add_argument("--episodes", type=int, required=True)
    gen.add_argument("--out", required=True, help="directory of example shards (re-running resumes)")
    gen.add_argument("--seed", type=int, default=0)
    gen.add_argument("--workers", type=int, default=1)
    gen.add_argument(
        "--agents",
        nargs="*",
        default=None,
        help="solver agents: scripted ones by name (default: all of them), `default` (the bundled policy) or "
        "a checkpoint directory (agent rollouts)",
    )
    gen.add_argument(
        "--games",
        nargs="+",
        default=None,
        help="prompts of the language-game episodes: `all` (the 17 a program judges) or names (default: the six "
        "of `make eval-model`)",
    )
    gen.set_defaults(handler=_generate)

    train = model_sub.add_parser("train", help="train an evaluation model on examples and recorded episodes")
    train.add_argument("data", nargs="+", help="example shards/directories or recorded session directories")
    train.add_argument("--out", required=True, help="model directory to write")
    train.add_argument("--preset", default="small", help="paper, small or tiny")
    train.add_argument("--steps", type=int, default=400)
    train.add_argument("--batch-size", type=int, default=32)
    train.add_argument("--lr", type=float, default=1e-3)
    train.add_argument("--seed", type=int, default=0)
    train.add_argument(
        "--ensemble", type=int, default=1, help="train N models (seeds seed..seed+N-1) and average them"
    )
    train.add_argument("--success-frame-head", action="store_true", help="add the success-frame head")
    train.add_argument(
        "--temporal-shift", action="store_true", help="temporal shift modules (TSM) in the CNN"
    )
    train.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=JSON",
        help="override a model config field, e.g. --set 'spatial_grid=[3, 4]' --set num_frames=32",
    )
    train.add_argument("--init-from", default=None, help="start from this model directory's weights")
    train.add_argument(
        "--agent-vision",
        default=None,
        metavar="AGENT_DIR",
        help="encode frames with this agent checkpoint's ResNet, frozen (e.g. training/policies/default)",
    )
    train.add_argument("--threads", type=int, default=None)
    train.add_argument("--held-out", nargs="*", default=None, help="score on these examples after training")
    train.add_argument("--json", action="store_true", help="print one JSON object only")
    train.set_defaults(handler=_train)

    score = model_sub.add_parser("score", help="balanced accuracy, calibration and R² across agents")
    score.add_argument("model", help="model directory")
    score.add_argument("data", nargs="+", help="labelled examples or recorded session directories")
    score.add_argument("--json", action="store_true", help="print one JSON object only")
    score.set_defaults(handler=_score)

    sessions = ev_sub.add_parser("sessions", help="interactive-evaluation success by prompt, with 95%% CIs")
    sessions.add_argument("dir", help="a session directory or a directory of sessions")
    sessions.add_argument(
        "--eval-model",
        default="auto",
        help="judges the episodes nothing else judged: auto (the bundled model if any), default, none or a "
        "model directory",
    )
    sessions.add_argument("--json", action="store_true", help="print one JSON object only")
    sessions.set_defaults(handler=_sessions)

    report = ev_sub.add_parser("report", help="one Markdown/HTML report with charts of every evaluation")
    report.add_argument("--out", default="out/report", help="directory for report.md, report.html, PNGs")
    report.add_argument("--probes", nargs="*", default=[], help="`playroom eval probes --json` outputs")
    report.add_argument("--sessions", default=None, help="recorded sessions (interactive evaluation)")
    report.add_argument(
        "--setter", default=None, help="recorded sessions for setter metrics (default: --sessions)"
    )
    report.add_argument(
        "--eval-model",
        default="auto",
        help="the evaluation model reported and judging unjudged session episodes: auto (the bundled model if "
        "any), default, none or a model directory",
    )
    report.add_argument("--eval-data", nargs="*", default=None, help="held-out examples to score it on")
    report.add_argument("--no-html", action="store_true", help="write only the Markdown")
    report.add_argument("--json", action="store_true", help="print the numbers as one JSON object")
    report.set_defaults(handler=_report)


def _fail(command: str, exc: Exception) -> int:
    print(f"playroom eval {command}: {exc}", file=sys.stderr)
    return 2


def _dump(value: dict) -> None:
    json.dump(value, sys.stdout)
    print()


def _generate(args: argparse.Namespace) -> int:
    from training.evaluation.agents import SOLVER_AGENTS
    from training.evaluation.data import ALL_GAMES, GenerateExamplesConfig, generate_examples

    try:
        config = GenerateExamplesConfig(
            out=args.out,
            episodes=args.episodes,
            seed=args.seed,
            workers=args.workers,
            agents=tuple(args.agents) if args.agents else SOLVER_AGENTS,
            **(
                {"games": ALL_GAMES if args.games == [ALL_GAMES] else tuple(args.games)} if args.games else {}
            ),
        )
    except ValueError as exc:
        return _fail("model generate", exc)
    written = generate_examples(config)
    print(f"wrote {written} examples into {args.out}; finished shards were skipped")
    return 0


def _overrides(items: list[str]) -> dict:
    """Returns `--set FIELD=JSON` items as config overrides; raises ValueError naming a malformed item."""
    from training.evaluation.configuration import EvalModelConfig

    names = set(EvalModelConfig.__dataclass_fields__)
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or name not in names:
            raise ValueError(f"--set {item!r}: need FIELD=JSON with FIELD one of {sorted(names)}")
        try:
            value = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"--set {name}: {text!r} is not JSON ({exc.msg})") from None
        out[name] = tuple(value) if isinstance(value, list) else value
    return out


def _train(args: argparse.Namespace) -> int:
    from pathlib import Path

    from training.evaluation.data import load_examples
    from training.evaluation.trainer import TrainEvalModelConfig, score, train

    try:
        config = TrainEvalModelConfig(
            data=tuple(args.data),
            out=args.out,
            preset=args.preset,
            overrides={
                k: True
                for k, on in (
                    ("success_frame_head", args.success_frame_head),
                    ("temporal_shift", args.temporal_shift),
                )
                if on
            }
            | _overrides(args.set),
            init_from=args.init_from,
            agent_vision_from=args.agent_vision,
            steps=args.steps,
            batch_size=args.batch_size,
            lr=args.lr,
            seed=args.seed,
            ensemble=args.ensemble,
            threads=args.threads,
        )
        summary = train(config, progress=not args.json)
        result = {k: v for k, v in summary.items() if k != "history"}
        if args.held_out:
            held = score(args.out, load_examples(args.held_out))
            Path(args.out, "held_out_score.json").write_text(json.dumps(held | {"data": args.held_out}))
            result["held_out"] = {k: v for k, v in held.items() if k != "probability"}
    except ValueError as exc:
        return _fail("model train", exc)
    if args.json:
        _dump(result)
    else:
        print(json.dumps(result, indent=1))
    return 0


def _score(args: argparse.Namespace) -> int:
    from training.evaluation.data import load_examples
    from training.evaluation.trainer import score

    try:
        result = score(args.model, load_examples(args.data))
    except ValueError as exc:
        return _fail("model score", exc)
    result.pop("probability")
    if args.json:
        _dump(result)
        return 0
    print(f"balanced accuracy {result['balanced_accuracy']:.4f} on {result['episodes']} episodes")
    print(f"R² across agents  {result['r2_across_agents']:.4f} (trend line)")
    for row in result.get("members", ()):
        print(
            f"  member {row['member']} alone: balanced accuracy {row['balanced_accuracy']:.4f}, "
            f"R² {row['r2_across_agents']:.4f}"
        )
    for agent, row in result["per_agent"].items():
        print(
            f"  {agent:14s} measured {row['measured_success']:.2f} predicted {row['predicted_success']:.2f}"
        )
    return 0


def _sessions(args: argparse.Namespace) -> int:
    from training.evaluation.bundled import resolve
    from training.session_eval import evaluate_sessions, markdown_table

    try:
        result = evaluate_sessions(args.dir, resolve(args.eval_model))
    except ValueError as exc:
        return _fail("sessions", exc)
    if args.json:
        _dump(result)
    else:
        print(markdown_table(result))
    return 0


def _report(args: argparse.Namespace) -> int:
    from training.report import ReportInputs, write_report

    inputs = ReportInputs(
        out=args.out,
        probes=tuple(args.probes),
        sessions=args.sessions,
        setter=args.setter,
        eval_model=args.eval_model,
        eval_data=tuple(args.eval_data) if args.eval_data else None,
        html=not args.no_html,
    )
    try:
        numbers = write_report(inputs)
    except ValueError as exc:
        return _fail("report", exc)
    if args.json:
        _dump(numbers)
    else:
        print(f"wrote {numbers['files']['markdown']}")
    return 0
