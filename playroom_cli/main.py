"""The `playroom` command: one entry point, one subcommand per job.

Each package contributes its subcommands through a `register_cli(sub, bench)` function in its own `cli`
module, where `sub` is the top-level subparsers object and `bench` the subparsers of `playroom bench`.
Registration must stay cheap (argparse only): heavy imports (mujoco, torch, pyarrow) happen inside the
command handlers, so `playroom --help` and the light play client start fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# Packages whose `cli.register_cli` adds subcommands, in the order they appear in `--help`.
_CLI_MODULES = ("sim.cli", "recordings.cli", "training.cli", "agent_server.cli", "playclient.cli")


def build_parser() -> argparse.ArgumentParser:
    """Returns the parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="playroom",
        description="Playroom: the MuJoCo Playroom, its recordings, agents and evaluation.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench = sub.add_parser("bench", help="run a benchmark and print JSON").add_subparsers(
        dest="bench", metavar="TARGET"
    )
    for name in _CLI_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a package without a CLI yet
            if exc.name != name:
                raise
            continue
        module.register_cli(sub, bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the `playroom` command line and returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = getattr(args, "handler", None)
    if handler is None:
        # `playroom` or `playroom bench` alone: show what can be run.
        target = parser if args.command in (None, "bench") and args.command is None else None
        (target or parser).print_help()
        return 0 if args.command is None else 2
    return int(handler(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
