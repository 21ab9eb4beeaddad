"""Copies a trained checkpoint into `training/policies/default/` (the bundled solver) or, with `--role
setter`, `training/policies/default_setter/` (the bundled setter), with its provenance.

    python tools/bundle_policy.py RUN/checkpoints/step_N --probes PROBES.json
    python tools/bundle_policy.py RUN/checkpoints/step_N --role setter --setter-metrics SETTER.json \
        --prompts go lift "position object" ...

Writes `model.safetensors` and `config.json` (what `training.policies.load_policy("default", role=...)`
reads) and `provenance.json`: the run's TrainConfig, the checkpoint step, its frames (steps x batch x unroll),
the hours it trained (over every resume, where the checkpoint records them), its precision, the data
directories, the weights' SHA-256, the run's last metrics, the probe results passed with `--probes` (`playroom eval probes --json` output), the setter
metrics passed with `--setter-metrics`, the prompts it was trained on (`--prompts`: a bundled setter
is only given those, `training.policies.trained_prompts`) and, for a run that started from another policy's
weights (`init_from`), that policy's weights' SHA-256 and provenance, read before anything is overwritten (a
second stage that fine-tunes the bundled policy replaces the very directory it started from).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESTS = {
    "solver": ROOT / "training" / "policies" / "default",
    "setter": ROOT / "training" / "policies" / "default_setter",
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, help="RUN/checkpoints/step_N")
    parser.add_argument("--probes", type=Path, help="`playroom eval probes --json` output for it")
    parser.add_argument(
        "--role", choices=tuple(DESTS), default="solver", help="which bundled policy it becomes"
    )
    parser.add_argument("--setter-metrics", type=Path, help="JSON of its measured setter metrics")
    parser.add_argument("--prompts", nargs="+", default=None, help="the prompts it was trained on")
    parser.add_argument("--dest", type=Path, help="write here instead of the role's bundled directory")
    args = parser.parse_args(argv)
    if args.prompts:
        from sim.prompts import PROMPTS

        unknown = [p for p in args.prompts if p not in PROMPTS]
        if unknown:
            parser.error(f"--prompts: {unknown} unknown; allowed: {list(PROMPTS)}")
    dest = args.dest or DESTS[args.role]
    checkpoint = args.checkpoint.resolve()
    run = checkpoint.parent.parent
    from training.agent.policy import file_sha256

    train_config = json.loads((run / "train_config.json").read_text(encoding="utf-8"))["train"]
    lineage = _init_lineage(train_config.get("init_from"))
    dest.mkdir(parents=True, exist_ok=True)
    for name in ("model.safetensors", "config.json"):
        shutil.copyfile(checkpoint / name, dest / name)
    trainer = json.loads((checkpoint / "trainer.json").read_text(encoding="utf-8"))
    metrics = [json.loads(line) for line in (run / "metrics.jsonl").read_text(encoding="utf-8").splitlines()]
    upto = [m for m in metrics if m["step"] <= trainer["step"]]
    trained_s = trainer.get("train_seconds")  # over every resume; absent in checkpoints older than it
    provenance = {
        "checkpoint": checkpoint.name,
        "step": trainer["step"],
        "frames": int(trainer["step"]) * int(train_config["batch_size"]) * int(train_config["unroll"]),
        "train_seconds": round(float(trained_s), 1) if trained_s is not None else None,
        "train_hours": round(float(trained_s) / 3600, 2) if trained_s is not None else None,
        "precision": trainer.get("precision", "fp32"),
        "data": {
            "directories": list(train_config.get("data", [])),
            "count": len(train_config.get("data", [])),
        },
        "weights_sha256": file_sha256(dest / "model.safetensors"),
        "train_config": train_config,
        "last_metrics": upto[-1] if upto else None,
        "probes": json.loads(args.probes.read_text(encoding="utf-8")) if args.probes else None,
        "role": args.role,
    }
    provenance |= lineage
    if args.setter_metrics:
        provenance["setter_metrics"] = json.loads(args.setter_metrics.read_text(encoding="utf-8"))
    if args.prompts:
        provenance["prompts"] = args.prompts
    (dest / "provenance.json").write_text(json.dumps(provenance, indent=1, sort_keys=True), encoding="utf-8")
    print(f"bundled {checkpoint} -> {dest} ({(dest / 'model.safetensors').stat().st_size / 1e6:.1f} MB)")
    return 0


def _init_lineage(init_from: str | None) -> dict:
    """Returns what the run started from: {"init_from_weights_sha256", "init_from_provenance"} (empty for a
    run from scratch); relative paths from the repository root, where `make` runs `playroom train`."""
    if not init_from:
        return {}
    from training.agent.policy import file_sha256

    source = Path(init_from) if Path(init_from).is_absolute() else ROOT / init_from
    out: dict = {}
    if (source / "model.safetensors").is_file():
        out["init_from_weights_sha256"] = file_sha256(source / "model.safetensors")
    if (source / "provenance.json").is_file():
        out["init_from_provenance"] = json.loads((source / "provenance.json").read_text(encoding="utf-8"))
    return out


if __name__ == "__main__":
    raise SystemExit(main())
