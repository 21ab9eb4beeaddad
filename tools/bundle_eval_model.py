"""Copies a trained evaluation model into `training/policies/eval_model/` (the bundled one that `playroom eval
sessions` and `playroom eval report` use by default, `--eval-model auto`), with its provenance.

    python tools/bundle_eval_model.py MODEL_DIR --score SCORE.json [--dest DIR]

MODEL_DIR is a directory written by `playroom eval model train` (`model.safetensors`, `eval_model.json`);
it must hold `held_out_score.json` (`train --held-out ...`), which is copied, so a report without
`--eval-data` still says what the bundled model scored and on which data. `--score` is a `playroom eval model
score --json` output over more held-out data (e.g. the bundled agent's own rollouts), kept in the
provenance. Refuses a model over `MAX_MB`, the limit on a bundled file.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEST = ROOT / "training" / "policies" / "eval_model"
MAX_MB = 50.0
FILES = ("model.safetensors", "eval_model.json", "held_out_score.json")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", type=Path, help="a directory written by `playroom eval model train`")
    parser.add_argument("--score", type=Path, help="`playroom eval model score --json` output for it")
    parser.add_argument("--dest", type=Path, default=DEST, help="write here instead of the bundled directory")
    args = parser.parse_args(argv)
    missing = [name for name in FILES if not (args.model / name).is_file()]
    if missing:
        parser.error(
            f"{args.model}: no {', '.join(missing)}; train it with --held-out (see `make bundled-eval-model`)"
        )
    size_mb = (args.model / "model.safetensors").stat().st_size / 1e6
    if size_mb > MAX_MB:
        parser.error(
            f"{args.model}: model.safetensors is {size_mb:.1f} MB; a bundled file is at most {MAX_MB:g} MB"
        )
    from training.agent.policy import file_sha256

    meta = json.loads((args.model / "eval_model.json").read_text(encoding="utf-8"))
    held = json.loads((args.model / "held_out_score.json").read_text(encoding="utf-8"))
    args.dest.mkdir(parents=True, exist_ok=True)
    for name in FILES:
        shutil.copyfile(args.model / name, args.dest / name)
    keys = (
        "episodes",
        "successes",
        "balanced_accuracy",
        "r2_across_agents",
        "r2_identity_across_agents",
        "data",
    )
    provenance = {
        "source": str(args.model.resolve()),
        "weights_sha256": file_sha256(args.dest / "model.safetensors"),
        "size_mb": round(size_mb, 2),
        "members": meta.get("members", 1),
        "threshold": meta["threshold"],
        "config": meta["config"],
        "training": {k: v for k, v in meta.get("summary", {}).items() if k != "history"},
        "held_out": {k: held[k] for k in keys if k in held},
    }
    if args.score:
        score = json.loads(args.score.read_text(encoding="utf-8"))
        provenance["score"] = {k: v for k, v in score.items() if k != "probability"}
    (args.dest / "provenance.json").write_text(
        json.dumps(provenance, indent=1, sort_keys=True), encoding="utf-8"
    )
    print(f"bundled {args.model} -> {args.dest} ({size_mb:.1f} MB)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
