"""`playroom serve` and `playroom bench server`: the agent server's command-line entry points."""

from __future__ import annotations

import argparse
import json
import sys


def register_cli(sub, bench) -> None:
    """Adds the agent server's subcommands to the `playroom` parser."""
    serve = sub.add_parser("serve", help="host live sessions: the policy plays, people set (over Zenoh)")
    add_server_arguments(serve)
    serve.set_defaults(handler=_serve)

    b = bench.add_parser("server", help="live-session loop rate, frame latency, drops, client CPU, capacity")
    b.add_argument("--quick", action="store_true", help="short runs (finishes in under 60 s)")
    b.add_argument("--json", action="store_true", help="print one JSON object only")
    b.add_argument(
        "--seconds", type=float, default=None, help="length of the main run (default 60, quick 15)"
    )
    b.set_defaults(handler=_bench)


def add_server_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the `playroom serve` options (also used by `playroom play`'s embedded server)."""
    parser.add_argument("--listen", default="tcp/127.0.0.1:7447", help="Zenoh endpoint (default: loopback)")
    parser.add_argument(
        "--connect", default="", help="also connect to this Zenoh router, e.g. tls/router.lan:7447"
    )
    parser.add_argument(
        "--allow-remote", action="store_true", help="allow a non-loopback --listen (use with --zenoh-config)"
    )
    parser.add_argument("--zenoh-config", default="", help="Zenoh JSON5 config file (TLS, user/password)")
    parser.add_argument(
        "--policy",
        default="auto",
        help="solver policy: auto (the bundled policy, or scripted if none is bundled), default (bundled), "
        "scripted, random, idle, or a checkpoint dir",
    )
    parser.add_argument(
        "--setter-policy",
        default="auto",
        help="who sets when a person plays the solver: auto (the bundled setter with the bundled solver, "
        "else scripted), default (bundled), scripted, random, idle, or a checkpoint dir",
    )
    parser.add_argument(
        "--repeat-utterances",
        action="store_true",
        help="let a trained agent say again what it said since it last heard the other player (default: held)",
    )
    parser.add_argument(
        "--setter-prompts",
        nargs="+",
        default=None,
        metavar="PROMPT",
        help="prompts the agent setter draws among when you play the solver (default: every prompt a program "
        'judges), e.g. --setter-prompts go lift "question about colour"',
    )
    parser.add_argument(
        "--reward-model",
        default="",
        help="reward-model checkpoint (RUN/reward_model/checkpoints/step_N of a GAIL run): viewers plot the "
        "solver's per-step reward",
    )
    parser.add_argument("--max-sessions", type=int, default=4)
    parser.add_argument("--record", default="out/sessions", help="record sessions here ('' to disable)")
    parser.add_argument("--viewer-size", default="320x240", help="WxH of the published JPEG frames")
    parser.add_argument(
        "--grace", type=float, default=30.0, help="seconds a session outlives its last client"
    )
    parser.add_argument(
        "--episode-limit",
        type=float,
        default=120.0,
        help="seconds before an unended episode times out (paper: 120)",
    )
    parser.add_argument(
        "--setter-hold",
        type=float,
        default=30.0,
        help="seconds an agent setter's further lines are held back after one it said, unless the solver "
        "speaks (0: none; docs/networking.md)",
    )
    parser.add_argument("--seed", type=int, default=0, help="base seed of rooms and policies")
    parser.add_argument("--server-id", default="", help="id in keys and session ids (default: random)")
    parser.add_argument("--log-level", default="INFO")


def config_from_args(args: argparse.Namespace):
    """Returns the `ServerConfig` the parsed options describe."""
    from agent_server.config import ServerConfig

    try:
        w, h = (int(v) for v in args.viewer_size.lower().split("x"))
    except ValueError:
        raise ValueError(f"--viewer-size: {args.viewer_size!r}; need WxH, e.g. 320x240") from None
    return ServerConfig(
        listen=args.listen,
        connect=args.connect,
        allow_remote=args.allow_remote,
        zenoh_config=args.zenoh_config,
        policy=args.policy,
        setter_policy=args.setter_policy,
        setter_prompts=tuple(args.setter_prompts) if args.setter_prompts else None,
        repeat_utterances=args.repeat_utterances,
        reward_model=args.reward_model,
        max_sessions=args.max_sessions,
        record_dir=args.record,
        viewer_size=(w, h),
        grace_s=args.grace,
        episode_limit_s=args.episode_limit,
        setter_hold_s=args.setter_hold,
        seed=args.seed,
        server_id=args.server_id,
    )


def _serve(args: argparse.Namespace) -> int:
    import logging
    import os
    import signal

    logging.basicConfig(level=args.log_level.upper(), format="%(asctime)s %(name)s %(levelname)s %(message)s")
    try:
        config = config_from_args(args)
    except ValueError as exc:
        print(f"playroom serve: {exc}", file=sys.stderr)
        return 2
    from agent_server.server import AgentServer

    server = AgentServer(config)
    # SIGTERM (the play client stopping its embedded server) saves every open episode, like Ctrl-C.
    signal.signal(signal.SIGTERM, lambda *_: server.request_stop())
    try:
        server.start()
    except Exception as exc:  # zenoh: address in use, a bad config file; a policy that does not load
        print(f"playroom serve: could not start on {config.listen}: {exc}", file=sys.stderr)
        server.stop()
        return 1
    print(f"playroom serve: server {server.server_id} on {config.listen}", flush=True)
    server.serve_forever()  # returns after `stop`: every episode saved, the Zenoh session closed
    # Skip interpreter finalisation: with torch loaded (a trained solver or setter), tearing down the native
    # thread pools beside Mesa's and Zenoh's threads could abort the process ("FATAL: exception not
    # rethrown", exit -6) after a clean stop, so a supervisor would see a crash where there was none.
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _bench(args: argparse.Namespace) -> int:
    from agent_server.bench import run_bench

    result = run_bench(quick=args.quick, seconds=args.seconds, log=None if args.json else print)
    print(json.dumps(result, indent=None if args.json else 2))
    return 0
