"""The recordings commands: `recordings check|repair`, `export rrd|lerobot|rating`, `rate serve|agreement`,
`import ratings` and `bench recordings`.

Registration imports only the standard library; each handler imports what it needs.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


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
    rating = export.add_parser(
        "rating", help="a batch of episodes for human raters (a page, or Label Studio)"
    )
    rating.add_argument("dir", help="a session directory or a directory of sessions")
    rating.add_argument("--out", required=True, help="the batch directory to create")
    _add_batch_arguments(rating)
    rating.add_argument(
        "--format",
        default="page",
        choices=("page", "label-studio"),
        help="the rating page, or a Label Studio import",
    )
    rating.add_argument(
        "--video-url-prefix", default="", help="label-studio: prefix of each task's videos/NNNNNN.mp4 URL"
    )
    rating.set_defaults(handler=_export_rating)

    rate = sub.add_parser(
        "rate", help="collect ratings of episodes and measure rater agreement"
    ).add_subparsers(dest="rate_command", metavar="ACTION")
    serve = rate.add_parser(
        "serve", help="serve a rating page on 127.0.0.1; store posted ratings in the episodes"
    )
    serve.add_argument(
        "dir", help="the recordings the ratings go into (a session or a directory of sessions)"
    )
    serve.add_argument("--port", type=int, default=8765, help="port on 127.0.0.1 (0 picks a free one)")
    serve.add_argument("--batch", help="serve this exported batch (default: export one from DIR now)")
    _add_batch_arguments(serve)
    serve.set_defaults(handler=_rate_serve)
    agreement = rate.add_parser("agreement", help="majority labels and rater agreement (the paper's table)")
    agreement.add_argument("dir", help="a session directory or a directory of sessions")
    agreement.add_argument(
        "--min-raters", type=int, default=2, help="count items with at least this many raters"
    )
    agreement.add_argument("--json", action="store_true", help="print one JSON object only")
    agreement.set_defaults(handler=_rate_agreement)

    imports = sub.add_parser("import", help="import data into recordings").add_subparsers(
        dest="import_command", metavar="WHAT"
    )
    ratings = imports.add_parser("ratings", help="a ratings JSON downloaded from a rating page")
    ratings.add_argument("file", help="the downloaded ratings file")
    ratings.add_argument("--into", help="the recordings (default: the source_dir recorded in the file)")
    ratings.set_defaults(handler=_import_ratings)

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

    from recordings.check import check_numbering, check_session, episode_ids_on_disk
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
    for problem in check_numbering({s.root: episode_ids_on_disk(s.root) for s in sessions}):
        bad += 1
        print(problem, file=sys.stderr)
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
    from recordings import schema
    from recordings.export_rrd import export_rrd
    from recordings.reader import SessionReader, iter_sessions
    from recordings.schema import FormatError

    if _no_dir(args.dir):
        return 2
    root = Path(args.dir)
    if not (root / schema.SESSION_INDEX).exists() and not schema.episode_dirs(root):
        sessions = [str(s.root) for s in iter_sessions(root)]
        if sessions:
            listed = ", ".join(sessions[:3]) + (f" and {len(sessions) - 3} more" if len(sessions) > 3 else "")
            count = f"{len(sessions)} session{'s' * (len(sessions) != 1)}"
            print(f"{args.dir}: a folder of {count}; export one of them: {listed}", file=sys.stderr)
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


def _add_batch_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--role", default="solver", choices=("solver", "setter"), help="whose success is rated"
    )
    parser.add_argument("--episodes", type=int, nargs="+", help="only these episode ids (of each session)")
    parser.add_argument("--seed", type=int, default=0, help="shuffles the episode order")
    parser.add_argument(
        "--frame-stride", type=int, default=1, help="show every n-th step (1: all 30 per second)"
    )
    parser.add_argument(
        "--include-stubs",
        action="store_true",
        help="rate stubs too: episodes with no instruction, seconds long, as /new leaves behind (left out by default)",
    )


def _rating_batch(args: argparse.Namespace, out: str) -> int:
    """Exports a rating batch from args.dir to `out`; returns an exit status."""
    from pathlib import Path

    from recordings.rating_export import (
        STUB_MAX_S,
        RatingExportConfig,
        export_label_studio,
        export_rating_page,
        is_stub,
    )
    from recordings.reader import iter_sessions

    episodes = []
    for session in iter_sessions(args.dir):
        episodes.extend(session)
        for problem in session.problems:
            print(f"skipped: {problem}", file=sys.stderr)
    try:
        config = RatingExportConfig(
            role=args.role,
            seed=args.seed,
            frame_stride=args.frame_stride,
            episode_ids=tuple(args.episodes) if args.episodes else None,
            video_url_prefix=getattr(args, "video_url_prefix", ""),
            include_stubs=args.include_stubs,
        )
        if not config.include_stubs:
            chosen = [
                e for e in episodes if config.episode_ids is None or e.start.episode_id in config.episode_ids
            ]
            stubs = sum(is_stub(e, config.fps) for e in chosen)
            if stubs:
                print(
                    f"left out {stubs} stub episodes (no instruction, under {STUB_MAX_S:g} s, as /new leaves "
                    "behind); --include-stubs rates them",
                    file=sys.stderr,
                )
        if getattr(args, "format", "page") == "label-studio":
            tasks = export_label_studio(episodes, out, config)
            print(f"wrote {len(tasks)} Label Studio tasks to {out} (tasks.json, label_config.xml, videos/)")
        else:
            batch = export_rating_page(episodes, out, config, source_dir=str(Path(args.dir).resolve()))
            print(f"wrote {len(batch['episodes'])} {args.role} episodes to {Path(out) / 'index.html'}")
    except (FileExistsError, ValueError) as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


def _export_rating(args: argparse.Namespace) -> int:
    if _no_dir(args.dir):
        return 2
    return _rating_batch(args, args.out)


def _rate_serve(args: argparse.Namespace) -> int:
    import signal
    import tempfile
    from pathlib import Path

    from recordings.rate_server import RatingServer

    if _no_dir(args.dir):
        return 2
    with tempfile.TemporaryDirectory(prefix="playroom-rate-") as tmp:
        batch = args.batch
        if batch is None:
            batch = str(Path(tmp) / "batch")
            status = _rating_batch(args, batch)
            if status:
                return status
        try:
            server = RatingServer(args.dir, batch, args.port)
        except (OSError, ValueError) as exc:
            print(f"cannot serve: {exc}", file=sys.stderr)
            return 1
        # SIGTERM ends like Ctrl-C, so the temporary batch is removed; stored ratings are already durable.
        signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
        print(f"serving {server.url} ; ratings go into {args.dir} (Ctrl-C stops)", flush=True)
        try:
            server.serve_forever()
        except KeyboardInterrupt:
            pass
        finally:
            server.httpd.server_close()
    return 0


def _rate_agreement(args: argparse.Namespace) -> int:
    import math

    from recordings.agreement import agreement_report

    if _no_dir(args.dir):
        return 2
    report = agreement_report(args.dir, min_raters=args.min_raters)

    def finite(value):  # JSON has no NaN: undefined rates print as null
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: finite(v) for k, v in value.items()}
        if isinstance(value, list):
            return [finite(v) for v in value]
        return value

    report = finite(report)
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"{report['ratings']} ratings of {report['items']} items")
    for row in report["rows"]:
        acc, bal = row["accuracy"], row["balanced_accuracy"]
        text = "n/a" if acc is None else f"{100 * acc:.2f} ± {100 * row['accuracy_ci95']:.2f}"
        btext = "n/a" if bal is None else f"{100 * bal:.2f} ± {100 * row['balanced_accuracy_ci95']:.2f}"
        print(
            f"{row['role']:6s} {row['player']:40s} items {row['items']:5d}  annotations {row['annotations']:6d}  "
            f"accuracy {text}  balanced {btext}"
        )
    for rater, value in report["raters"].items():
        agreement = "n/a" if value["agreement"] is None else f"{100 * value['agreement']:.1f}%"
        print(f"rater {rater}: {agreement} with the others' majority over {value['items']} items")
    for problem in report["problems"]:
        print(f"skipped: {problem}", file=sys.stderr)
    return 0


def _import_ratings(args: argparse.Namespace) -> int:
    from pathlib import Path

    from recordings.rating_import import import_ratings
    from recordings.ratings import RatingError

    try:
        document = json.loads(Path(args.file).read_bytes())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        print(f"{args.file}: not a readable JSON file ({exc})", file=sys.stderr)
        return 1
    into = args.into or (document.get("source_dir") if isinstance(document, dict) else None)
    if not into:
        print(f"{args.file}: names no source_dir; pass --into DIR", file=sys.stderr)
        return 2
    if _no_dir(into):
        return 2
    try:
        report = import_ratings(document, into)
    except (RatingError, ValueError) as exc:
        print(f"{args.file}: {exc}; nothing was imported", file=sys.stderr)
        return 1
    print(f"stored {report.stored} ratings in {into} ({report.duplicates} were already there)")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from recordings.bench import QUICK, BenchConfig, run_benchmark

    config = replace(QUICK if args.quick else BenchConfig(), codec=args.codec, frames_from=args.frames)
    result = run_benchmark(config)
    print(json.dumps(result) if args.json else json.dumps(result, indent=2))
    return 0
