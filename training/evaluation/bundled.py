"""The bundled evaluation model (`training/policies/eval_model/`, when one is bundled) and how a command names
an evaluation model: "auto" (the bundled one if there is one, else none), "default" (the bundled one, or a
clear error), "none", or a directory written by `playroom eval model train`.

`Judge` gives unjudged recorded episodes the model's verdict: `playroom eval sessions` and `playroom eval
report` use it for episodes that have neither ratings, a live verdict nor a task check (freestyle, or a
typed instruction no program reads).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

AUTO, DEFAULT, NONE = "auto", "default", "none"


def bundled_dir() -> Path:
    """Returns the directory of the bundled evaluation model (it may hold none)."""
    return Path(str(resources.files("training").joinpath("policies", "eval_model")))


def has_bundled() -> bool:
    """Returns whether an evaluation model is bundled."""
    from training.evaluation.trainer import META_FILE, MODEL_FILE

    return (bundled_dir() / META_FILE).is_file() and (bundled_dir() / MODEL_FILE).is_file()


def resolve(name: str | None) -> Path | None:
    """Returns the model directory a name means (None for none); raises ValueError naming what is wrong."""
    from training.evaluation.trainer import META_FILE

    if name is None or name == NONE:
        return None
    if name == AUTO:
        return bundled_dir() if has_bundled() else None
    if name == DEFAULT:
        if not has_bundled():
            raise ValueError(
                f"--eval-model default: no evaluation model is bundled in {bundled_dir()}; pass auto, none "
                "or a directory written by `playroom eval model train`"
            )
        return bundled_dir()
    path = Path(name)
    if not (path / META_FILE).is_file():
        raise ValueError(
            f"--eval-model {name!r}: no {META_FILE} there; allowed: {AUTO}, {DEFAULT}, {NONE} or a directory "
            "written by `playroom eval model train`"
        )
    return path


class Judge:
    """An evaluation model loaded once, deciding success for examples (`training.evaluation.data`)."""

    def __init__(self, directory: str | Path) -> None:
        from training.evaluation.trainer import load

        self.directory = Path(directory)
        self.model, self.threshold, self.meta = load(self.directory)

    @property
    def num_frames(self) -> int:
        return int(self.model.config.num_frames)

    def probabilities(self, rows: list[dict]):
        """Returns the model's success probability for each example row (`make_example` arrays)."""
        import numpy as np

        from training.evaluation.data import stack
        from training.evaluation.modeling import EvalEnsemble
        from training.evaluation.trainer import frozen_features, predict, prepare

        if not rows:
            return np.zeros(0)
        examples = prepare(stack(rows, ["?"] * len(rows), ["?"] * len(rows)), self.model.config)
        if self.model.config.vision == "agent":
            first = self.model.members[0] if isinstance(self.model, EvalEnsemble) else self.model
            examples = frozen_features(first, examples)
        return predict(self.model, examples)

    def describe(self) -> dict:
        """Returns what a report says of the model: where it is, its threshold and its held-out score."""
        import json

        held = self.directory / "held_out_score.json"
        description = {
            "dir": str(self.directory),
            "threshold": self.threshold,
            "bundled": self.directory == bundled_dir(),
        }
        if held.is_file():
            score = json.loads(held.read_text(encoding="utf-8"))
            for key in ("balanced_accuracy", "r2_across_agents", "episodes", "data"):
                if key in score:
                    description[f"held_out_{key}"] = score[key]
        return description
