"""`playroom play`: type instructions in the terminal, watch the agent in a Rerun viewer (the main job).

Without `--connect` it starts `playroom serve` on a free loopback port as a child process and stops it
(SIGTERM: the server saves the open episode) on exit. Module-level imports are stdlib only.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from playclient.embedded_server import start_server, stop_server


def register_cli(sub, bench) -> None:
    """Adds `playroom play` to the `playroom` parser."""
    play = sub.add_parser(
        "play", help="play a live session: type instructions, watch in the Rerun web viewer"
    )
    play.add_argument("--connect", default="", help="Zenoh endpoint of a running server (default: start one)")
    play.add_argument("--viewer", choices=("web", "native", "none"), default="web")
    play.add_argument("--web-port", type=int, default=9090, help="port of the local web viewer")
    play.add_argument("--grpc-port", type=int, default=9876, help="port of the viewer's data stream")
    play.add_argument(
        "--frame-hz",
        type=float,
        default=None,
        help="steps a second sent to the web viewer (default 4: a software-rendered page paints 1-3 frames "
        "a second, each of the newest step; raise it where the browser has a GPU)",
    )
    play.add_argument(
        "--policy",
        default="auto",
        help="the embedded server's policy: auto (the bundled policy, or scripted if none is bundled), "
        "default, scripted, random, idle, or a checkpoint dir",
    )
    play.add_argument(
        "--setter-policy",
        default="auto",
        help="who sets for you under --role solver: auto (the bundled setter with the bundled solver, else "
        "scripted), default, scripted, random, idle, or a checkpoint dir",
    )
    play.add_argument(
        "--repeat-utterances",
        action="store_true",
        help="the embedded server lets a trained agent say again what it said since it last heard you",
    )
    play.add_argument(
        "--setter-prompts",
        nargs="+",
        default=None,
        metavar="PROMPT",
        help="under --role solver: the prompts the embedded server's agent setter draws among (default: every "
        "prompt a program judges)",
    )
    play.add_argument(
        "--reward-model",
        default="",
        help="the embedded server hosts this reward-model checkpoint: the viewer plots the solver's reward",
    )
    play.add_argument("--seed", type=int, default=None, help="room seed of the first episode")
    play.add_argument("--role", choices=("setter", "solver"), default="setter", help="the role you play")
    play.add_argument(
        "--server", default="", help="the server's id, behind a router with several (default: any)"
    )
    play.add_argument("--join", default="", help="join this session id in --role (two people, one room)")
    play.add_argument(
        "--invite", default="", help="with --join: the invite code the session's owner has (/invite)"
    )
    play.add_argument("--script", default="", help="run timed lines from FILE ('SECONDS LINE'), then quit")
    play.add_argument("--record", default="out/sessions", help="the embedded server records here")
    play.add_argument("--zenoh-config", default="", help="Zenoh JSON5 config file (TLS, user/password)")
    play.add_argument("--stats", default="", help="write the client's frame, latency and CPU numbers to FILE")
    play.set_defaults(handler=_play)

    b = bench.add_parser("viewer", help="the web viewer in headless Chromium: first frame and lag, as JSON")
    b.add_argument("--json", action="store_true", help="print one JSON object only")
    b.add_argument("--seconds", type=float, default=60.0, help="how long the page is watched")
    b.add_argument("--open-after", type=float, default=20.0, help="seconds of play before the page opens")
    b.add_argument("--policy", default="auto", help="the embedded server's policy (as `playroom play`)")
    b.add_argument("--chromium", default="/usr/bin/chromium", help="the Chromium binary")
    b.add_argument("--frame-hz", type=float, default=None, help="as `playroom play --frame-hz`")
    b.set_defaults(handler=_bench_viewer)


def _play(args: argparse.Namespace) -> int:
    from playclient.commands import Commands, parse_script
    from playclient.session import Session, SessionError

    script = None
    if args.script:
        try:
            script = parse_script(Path(args.script).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            print(f"playroom play: --script: {exc}", file=sys.stderr)
            return 2
    server, endpoint = None, args.connect
    if not endpoint:
        log_path = Path("out") / "play-server.log"
        extra = ("--setter-policy", args.setter_policy)
        extra += ("--setter-prompts", *args.setter_prompts) if args.setter_prompts else ()
        extra += ("--repeat-utterances",) if args.repeat_utterances else ()
        extra += ("--reward-model", args.reward_model) if args.reward_model else ()
        server, endpoint = start_server(args.policy, args.record, log_path, extra)
        print(f"started the agent server on {endpoint} (log: {log_path})", flush=True)
    if script is None:
        client_log = Path("out") / "play-client.log"
        library_logs_to(client_log)
        print(f"library logs (Rerun, Zenoh): {client_log}", flush=True)
    session = None
    try:
        try:
            session = Session.connect(
                endpoint,
                human_role=args.role,
                seed=args.seed,
                join=args.join,
                invite=args.invite,
                timeout=60.0,
                config_file=args.zenoh_config,
                server_id=args.server,
            )
        except SessionError as exc:
            print(f"playroom play: {exc}", file=sys.stderr)
            return 1
        viewer = _viewer(args)
        if viewer is not None:
            session.listeners.append(viewer)
        commands = Commands(session)
        print(
            f"session {session.session_id}: you are the {session.role}. Type an instruction, /help for commands."
        )
        first = commands.connect_line()
        if first:
            print(first, flush=True)
        cpu0, wall0 = time.process_time(), time.monotonic()
        if script is not None:
            _run_script(commands, script)
        else:
            from playclient.terminal import run_terminal

            run_terminal(commands, Path.home() / ".cache" / "playroom" / "play_history")
        if args.stats:
            _write_stats(args.stats, commands, time.process_time() - cpu0, time.monotonic() - wall0)
        if session.gone:
            print(f"playroom play: {session.gone}", file=sys.stderr)
            return 1
        return 0
    finally:
        if session is not None:
            try:
                session.close(end_session=not args.join)
            except Exception as exc:  # the server may be gone already; nothing left to save here
                print(f"playroom play: leaving: {exc}", file=sys.stderr)
        if server is not None:
            code = stop_server(server)
            print(f"agent server stopped ({code}); recordings in {args.record}/", flush=True)


def library_logs_to(path: Path) -> None:
    """Sends what libraries log to `path`, so nothing writes over the prompt: Python's `logging`, and
    whatever writes to file descriptor 2 (the Rust logs of Rerun and Zenoh, e.g. `WARN re_quota_channel`);
    `sys.stderr` stays on the terminal, for our own messages."""
    import logging

    path.parent.mkdir(parents=True, exist_ok=True)
    sys.stderr.flush()
    terminal = os.dup(2)
    log_fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
    os.dup2(log_fd, 2)
    os.close(log_fd)
    sys.stderr = os.fdopen(terminal, "w", buffering=1, encoding=sys.stderr.encoding, errors="replace")
    handler = logging.FileHandler(path, encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s %(message)s"))
    logging.basicConfig(level=logging.INFO, handlers=[handler], force=True)


def _bench_viewer(args: argparse.Namespace) -> int:
    from playclient.viewer_bench import run_viewer_bench

    try:
        result = run_viewer_bench(
            args.seconds,
            args.open_after,
            args.policy,
            args.chromium,
            log=None if args.json else print,
            frame_hz=args.frame_hz,
        )
    except (FileNotFoundError, ImportError) as exc:
        print(f"playroom bench viewer: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))
    return 0


def _viewer(args: argparse.Namespace):
    if args.viewer == "none":
        return None
    from playclient.viewer import Viewer

    viewer = Viewer(args.viewer, web_port=args.web_port, grpc_port=args.grpc_port, frame_hz=args.frame_hz)
    if viewer.url:
        print(f"Rerun web viewer: {viewer.url}", flush=True)
    return viewer


def _run_script(commands, script: list[tuple[float, str]]) -> None:
    start = time.monotonic()
    for at, line in script:
        delay = at - (time.monotonic() - start)
        if delay > 0:
            time.sleep(delay)
        if commands.session.gone:
            return
        print(f"> {line}", flush=True)
        if not commands.run(line):
            return


def _write_stats(path: str, commands, cpu_s: float, wall_s: float) -> None:
    session = commands.session
    lat = sorted(session.latencies_ms)

    def pct(p: float) -> float:
        return lat[min(len(lat) - 1, int(p / 100 * len(lat)))] if lat else float("nan")

    stats = {
        "frames_received": session.frames_received,
        "steps_missed": session.steps_missed,
        "frame_latency_ms_p50": pct(50),
        "frame_latency_ms_p99": pct(99),
        "cpu_percent": 100.0 * cpu_s / wall_s if wall_s > 0 else 0.0,
        "wall_s": wall_s,
        "instruction_steps": commands.instruction_steps,
        "pid": os.getpid(),
    }
    Path(path).write_text(json.dumps(stats))
