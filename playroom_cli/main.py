"""The `playroom` command: one entry point, one subcommand per job.

Each package contributes its subcommands through a `register_cli(sub, bench)` function in its own `cli`
module, where `sub` is the top-level subparsers object and `bench` the subparsers of `playroom bench`.
Registration must stay cheap (argparse only): heavy imports (mujoco, torch, pyarrow) happen inside the
command handlers, so `playroom --help` and the light play client start fast.
"""

from __future__ import annotations

import argparse
import importlib
import os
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
        # `playroom` alone, or a command with subcommands alone (`playroom rate`): show what can be run.
        (_command_parser(parser, args.command) or parser).print_help()
        return 0 if args.command is None else 2
    try:
        return int(handler(args) or 0)
    except USER_ERRORS as exc:
        # A mistake on the command line (a missing file, a bad value) ends with its one-line reason.
        if os.environ.get("PLAYROOM_TRACEBACK"):
            raise
        print(f"playroom {args.command}: {_reason(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


USER_ERRORS = (FileNotFoundError, NotADirectoryError, IsADirectoryError, PermissionError, ValueError)
"""What a command's handler raises for bad input (the message names what and how to fix it): printed as
one line, not a traceback; `PLAYROOM_TRACEBACK=1` shows the traceback."""


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    return str(exc) or type(exc).__name__


def _command_parser(parser: argparse.ArgumentParser, command: str | None) -> argparse.ArgumentParser | None:
    """Returns the parser of a top-level command (None for none)."""
    for action in parser._subparsers._group_actions if parser._subparsers else ():
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            return action.choices[command]
    return None


if __name__ == "__main__":
    sys.exit(main())
