"""What a solver answered in its probe question episodes: the most common answers and the funnel stages.

    python tools/probe_answers.py runs/baseline/probes_s1.json [MORE.json ...] [--top 8] [--json]

Reads `playroom eval probes --json` files (each episode's `answer` and `stage`) and prints, per file and
question task, the answers said most often and how many episodes stopped at each stage, e.g. how often
an answer was only a phrase's lead words ("it", "there": a word of the wrong kind).
"""

from __future__ import annotations

import argparse
import collections
import json
import sys

QUESTIONS = ("colour", "existence", "count")


def summary(result: dict, top: int = 8) -> dict:
    """Returns {task: {"answers": [[answer, n], ...], "stages": {stage: n}}} of one probe result."""
    out = {}
    for kind in QUESTIONS:
        episodes = result.get("outcomes", {}).get(kind, [])
        if not episodes:
            continue
        answers = collections.Counter(e.get("answer") for e in episodes)
        stages = collections.Counter(e.get("stage") for e in episodes)
        out[kind] = {
            "episodes": len(episodes),
            "answers": [[a, n] for a, n in answers.most_common(top)],
            "stages": dict(sorted(stages.items())),
        }
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("probes", nargs="+", help="playroom eval probes --json files")
    parser.add_argument("--top", type=int, default=8, help="answers listed per task")
    parser.add_argument("--json", action="store_true", help="one JSON object, by file")
    args = parser.parse_args(argv)
    results = {}
    for path in args.probes:
        with open(path, encoding="utf-8") as f:
            results[path] = summary(json.load(f), args.top)
    if args.json:
        print(json.dumps(results))
        return 0
    for path, tasks in results.items():
        print(path)
        for kind, row in tasks.items():
            said = ", ".join(f"{a!r} {n}" for a, n in row["answers"])
            print(f"  {kind:9} {row['stages']}  answers: {said}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
