"""Copies a trained checkpoint into `training/policies/default/` (the bundled policy) with its provenance.

    python tools/bundle_policy.py RUN/checkpoints/step_N --probes PROBES.json

Writes `model.safetensors` and `config.json` (what `training.policies.load_policy("default")` reads) and
`provenance.json`: the run's TrainConfig, the checkpoint step, the weights' SHA-256, the run's wall time
from its metrics, and the probe results passed with `--probes` (`playroom eval probes --json` output).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEST = ROOT / "training" / "policies" / "default"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, help="RUN/checkpoints/step_N")
    parser.add_argument("--probes", type=Path, help="`playroom eval probes --json` output for it")
    args = parser.parse_args()
    checkpoint = args.checkpoint.resolve()
    run = checkpoint.parent.parent
    from training.agent.policy import file_sha256

    DEST.mkdir(parents=True, exist_ok=True)
    for name in ("model.safetensors", "config.json"):
        shutil.copyfile(checkpoint / name, DEST / name)
    trainer = json.loads((checkpoint / "trainer.json").read_text(encoding="utf-8"))
    metrics = [json.loads(line) for line in (run / "metrics.jsonl").read_text(encoding="utf-8").splitlines()]
    upto = [m for m in metrics if m["step"] <= trainer["step"]]
    provenance = {
        "checkpoint": checkpoint.name,
        "step": trainer["step"],
        "weights_sha256": file_sha256(DEST / "model.safetensors"),
        "train_config": json.loads((run / "train_config.json").read_text(encoding="utf-8"))["train"],
        "last_metrics": upto[-1] if upto else None,
        "probes": json.loads(args.probes.read_text(encoding="utf-8")) if args.probes else None,
    }
    (DEST / "provenance.json").write_text(json.dumps(provenance, indent=1, sort_keys=True), encoding="utf-8")
    print(f"bundled {checkpoint} -> {DEST} ({(DEST / 'model.safetensors').stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
