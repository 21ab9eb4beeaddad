"""Seconds of training between two checkpoints of one run: what another arm gets for an equal-time comparison.

    python tools/train_seconds.py START_CHECKPOINT END_CHECKPOINT

prints END's `train_seconds` (`trainer.json`; it counts across resumes, and a run resumed in a copied
directory keeps counting) minus START's. `make dagger-vs-bc` gives the DAgger arm, which starts from START,
this as its time budget, and pairs it with END.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def train_seconds(checkpoint: Path) -> float:
    """Returns a checkpoint's seconds of training in all; ValueError naming the file when it has none."""
    path = checkpoint / "trainer.json"
    try:
        return float(json.loads(path.read_text(encoding="utf-8"))["train_seconds"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: no train_seconds to read ({exc.__class__.__name__})") from None


def between(start: Path, end: Path) -> float:
    """Returns the seconds trained from checkpoint `start` to checkpoint `end` (ValueError if negative)."""
    seconds = train_seconds(end) - train_seconds(start)
    if seconds < 0:
        raise ValueError(f"{end} trained {-seconds:.0f} s less than {start}; give the earlier one first")
    return seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("start", type=Path, help="a checkpoint directory (RUN/checkpoints/step_00007500)")
    parser.add_argument("end", type=Path, help="a later checkpoint of the same run")
    args = parser.parse_args(argv)
    try:
        print(f"{between(args.start, args.end):.0f}")
    except ValueError as exc:
        print(f"train_seconds: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
