"""`playroom recordings check|repair`, `playroom export rrd|lerobot` and `playroom bench recordings`.

Registration imports only the standard library; each handler imports what it needs.
"""

from __future__ import annotations

import argparse
import json
import sys


def register_cli(sub: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    """Adds the recordings subcommands to the `playroom` parser."""
    recordings = sub.add_parser("recordings", help="check and repair recorded sessions").add_subparsers(
        dest="recordings_command", metavar="ACTION"
    )
    check = recordings.add_parser("check", help="validate sessions; name every bad file")
    check.add_argument("dir", help="a session directory or a directory of sessions")
    check.add_argument("--decode-frames", action="store_true", help="also decode every frame (slower)")
    check.set_defaults(handler=_check)
    repair = recordings.add_parser("repair", help="finish episodes a crash cut off and rebuild the index")
    repair.add_argument("dir", help="a session directory or a directory of sessions")
    repair.set_defaults(handler=_repair)

    export = sub.add_parser("export", help="export recordings to other tools").add_subparsers(
        dest="export_command", metavar="FORMAT"
    )
    rrd = export.add_parser("rrd", help="an episode as a Rerun .rrd recording")
    rrd.add_argument("dir", help="the session directory")
    rrd.add_argument("--episode", type=int, default=0, help="episode id (default 0)")
    rrd.add_argument("--out", required=True, help="the .rrd file to write")
    rrd.set_defaults(handler=_export_rrd)
    lerobot = export.add_parser("lerobot", help="sessions as a LeRobotDataset v3 directory")
    lerobot.add_argument("dir", help="a session directory or a directory of sessions")
    lerobot.add_argument("--out", required=True, help="the dataset directory to create")
    lerobot.add_argument(
        "--role", default="solver", choices=("setter", "solver"), help="whose actions and camera"
    )
    lerobot.add_argument("--fps", type=int, default=30, help="frames per second of the dataset")
    lerobot.set_defaults(handler=_export_lerobot)

    bench_parser = bench.add_parser(
        "recordings", help="codec size/quality, writer overhead, read/unroll speed"
    )
    bench_parser.add_argument("--json", action="store_true", help="print one JSON object only")
    bench_parser.add_argument("--quick", action="store_true", help="a short run (< 30 s)")
    bench_parser.add_argument("--codec", default="png", choices=("png", "h264"), help="frame codec")
    bench_parser.add_argument(
        "--frames",
        default="rendered",
        choices=("rendered", "synthetic"),
        help="real renders or procedural frames",
    )
    bench_parser.set_defaults(handler=_bench)


def _no_dir(path: str) -> bool:
    from pathlib import Path

    if Path(path).is_dir():
        return False
    print(f"{path}: not a directory; pass a session directory or a directory of sessions", file=sys.stderr)
    return True


def _check(args: argparse.Namespace) -> int:
    from pathlib import Path

    from recordings.check import check_session
    from recordings.reader import iter_sessions

    if _no_dir(args.dir):
        return 2
    sessions = list(iter_sessions(Path(args.dir)))
    if not sessions:
        print(
            f"{args.dir}: no session found (expected session.json or episode-* directories)", file=sys.stderr
        )
        return 2
    bad = 0
    for session in sessions:
        problems = check_session(session.root, decode_frames=args.decode_frames)
        bad += len(problems)
        for problem in problems:
            print(problem, file=sys.stderr)
        print(f"{session.root}: {len(session.episode_dirs)} episodes, {len(problems)} problems")
    return 1 if bad else 0


def _repair(args: argparse.Namespace) -> int:
    from pathlib import Path

    from recordings.check import repair_session
    from recordings.reader import iter_sessions

    if _no_dir(args.dir):
        return 2
    sessions = list(iter_sessions(Path(args.dir)))
    if not sessions:
        print(f"{args.dir}: no session found", file=sys.stderr)
        return 2
    failed = 0
    for session in sessions:
        report = repair_session(session.root)
        for episode_id in report.finished:
            print(
                f"{session.root}: episode {episode_id} recovered, {report.steps_recovered[episode_id]} steps"
            )
        for path in report.set_aside:
            print(f"{path}: unreadable chunk set aside", file=sys.stderr)
        for problem in report.unrecoverable:
            print(f"{problem} (left in place)", file=sys.stderr)
        failed += len(report.unrecoverable)
    return 1 if failed else 0


def _export_rrd(args: argparse.Namespace) -> int:
    from recordings.export_rrd import export_rrd
    from recordings.reader import SessionReader
    from recordings.schema import FormatError

    if _no_dir(args.dir):
        return 2
    try:
        episode = SessionReader(args.dir).episode(args.episode)
    except (KeyError, FormatError) as exc:
        print(f"{args.dir}: {exc}", file=sys.stderr)
        return 1
    export_rrd(episode, args.out)
    print(f"wrote {args.out}")
    return 0


def _export_lerobot(args: argparse.Namespace) -> int:
    from recordings.export_lerobot import LeRobotExportConfig, export_lerobot
    from recordings.reader import iter_sessions

    if _no_dir(args.dir):
        return 2
    episodes = []
    for session in iter_sessions(args.dir):
        episodes.extend(session)
        for problem in session.problems:
            print(f"skipped: {problem}", file=sys.stderr)
    try:
        export_lerobot(episodes, args.out, LeRobotExportConfig(role=args.role, fps=args.fps))
    except (FileExistsError, ValueError) as exc:
        print(exc, file=sys.stderr)
        return 1
    print(f"wrote {len(episodes)} episodes to {args.out}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from recordings.bench import QUICK, BenchConfig, run_benchmark

    config = replace(QUICK if args.quick else BenchConfig(), codec=args.codec, frames_from=args.frames)
    result = run_benchmark(config)
    print(json.dumps(result) if args.json else json.dumps(result, indent=2))
    return 0
