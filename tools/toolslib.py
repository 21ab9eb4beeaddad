"""What the tools share: the environment's commands, running one where it can be seen, and a probe file
that is written whole or not at all (so a tool interrupted mid-probe redoes only that file)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBE_PROMPTS = (
    "go",
    "lift",
    "position object",
    "question about colour",
    "question about existence",
    "count",
)
"""The six probe games, as `playroom generate --prompts` names them."""
PROBE_KINDS = ("colour", "existence", "count", "go", "lift", "position")
"""The probe tasks, as `playroom eval probes --json` keys them."""
SESSION_EPISODES = 25
"""Episodes per generated session (training.generate.SESSION_EPISODES)."""


def bin_path(name: str) -> str:
    """Returns the path of a command installed beside this Python (the `.venv`'s `playroom`)."""
    return str(Path(sys.executable).with_name(name))


def run_command(command: list[str], stdout=None, env=None) -> None:
    """Prints the command, then runs it from the repository root; raises if it fails."""
    print("+", " ".join(command), flush=True)
    subprocess.run(command, check=True, stdout=stdout, env=env, cwd=ROOT)


def probe_into(run, checkpoint: Path, seed: int, episodes: int, target: Path) -> None:
    """Plays `playroom eval probes --solver CHECKPOINT --seed SEED --json` into `target` through `run` (a
    `run_command`), unless a probe file is already there."""
    if target.is_file() and target.stat().st_size:
        return
    partial = target.with_suffix(".json.tmp")
    with open(partial, "w", encoding="utf-8") as sink:
        run(
            [bin_path("playroom"), "eval", "probes", "--solver", str(checkpoint)]
            + ["--episodes", str(episodes), "--seed", str(seed), "--json"],
            stdout=sink,
        )
    partial.replace(target)
