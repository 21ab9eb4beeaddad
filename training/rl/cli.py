"""CLI pieces of interactive training: `playroom train` on a `kind: gail` config, `playroom eval
counterfactual`. Module-level imports are stdlib only (the `playroom` parser imports this)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

GAIL_RUN_CONFIG = "gail_config.json"
"""What a GAIL run directory holds instead of the BC trainer's train_config.json."""


def register_counterfactual_cli(ev_sub) -> None:
    """Adds `eval counterfactual` to the `playroom eval` subcommands."""
    cf = ev_sub.add_parser(
        "counterfactual", help="rerun a reward model over an episode with an altered instruction"
    )
    cf.add_argument("episode", help="a recorded episode directory (DIR/session-NNNN/episode-NNNNNN)")
    cf.add_argument(
        "--instruction", required=True, help='the altered setter instruction, e.g. "lift the red robot"'
    )
    cf.add_argument(
        "--reward-model", required=True, metavar="DIR", help="a reward_model checkpoint directory"
    )
    cf.add_argument("--out", metavar="PNG", help="plot both reward traces here")
    cf.set_defaults(handler=_counterfactual)


def is_gail(args: argparse.Namespace) -> bool:
    """Returns whether `playroom train` got a GAIL config (`kind: gail`) or a GAIL run to resume."""
    if args.resume:
        return (Path(args.resume) / GAIL_RUN_CONFIG).is_file()
    if args.config:
        from training.rl.config import config_kind

        return config_kind(args.config) == "gail"
    return False


def train_gail(args: argparse.Namespace) -> int:
    """Runs `playroom train` for a GAIL config or run."""
    from training.rl.distributed import main

    budget = getattr(args, "time_budget", None)
    return main(args.config, args.resume, args.steps, getattr(args, "ray_address", None), budget)


def _counterfactual(args: argparse.Namespace) -> int:
    from training.rl.counterfactual import counterfactual_traces, plot_traces

    try:
        traces = counterfactual_traces(args.episode, args.instruction, args.reward_model)
    except (FileNotFoundError, ValueError) as exc:
        print(f"playroom eval counterfactual: {exc}", file=sys.stderr)
        return 2
    if args.out:
        traces["png"] = str(plot_traces(traces, args.out))
    json.dump(traces, sys.stdout)
    print()
    return 0
