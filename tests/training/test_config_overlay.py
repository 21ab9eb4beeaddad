"""Training config overlays: every repository config resolves and validates; an overlay merges mappings key
by key, replaces everything else, and refuses unknown keys, missing bases, cycles and a change of kind."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from training.agent.trainer import TrainConfig
from training.config_overlay import resolve_config
from training.rl.config import GailTrainConfig, config_kind

ROOT = Path(__file__).resolve().parents[2]
RECIPES = sorted((ROOT / "configs" / "train").glob("*.yaml"))
EXPERIMENTS = sorted((ROOT / "configs" / "experiments").glob("*.yaml"))


def _load(path: Path) -> TrainConfig | GailTrainConfig:
    return (GailTrainConfig if config_kind(path) == "gail" else TrainConfig).from_yaml(path)


@pytest.mark.parametrize("path", RECIPES + EXPERIMENTS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_repository_config_resolves_and_validates(path):
    config = _load(path)  # __post_init__ validates, the agent config included
    assert config.data
    if isinstance(config, GailTrainConfig):
        config.discriminator_config()
    if path in EXPERIMENTS:  # an experiment arm is an overlay on a recipe, not a copy of one
        assert "base" in yaml.safe_load(path.read_text(encoding="utf-8")), path.name


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_an_overlay_merges_mappings_key_by_key_and_replaces_everything_else(tmp_path):
    _write(tmp_path / "train" / "base.yaml", "data: [a, b]\nout: runs/base\nagent: {referent_weight: 3.0}\n")
    _write(tmp_path / "exp" / "mid.yaml", "base: ../train/base.yaml\nout: runs/mid\nsteps: 7\n")
    leaf = _write(tmp_path / "exp" / "leaf.yaml", "base: mid.yaml\ndata: [c]\nagent: {motor_weight: 0.5}\n")
    config = TrainConfig.from_yaml(leaf)
    assert config == TrainConfig(
        data=("c",), out="runs/mid", steps=7, agent={"referent_weight": 3.0, "motor_weight": 0.5}
    )
    assert config.agent_config().referent_weight == 3.0 and config.agent_config().motor_weight == 0.5

    _write(
        tmp_path / "train" / "bg.yaml",
        "kind: gail\ndata: [a]\nout: o\ndiscriminator_overrides: {augment: false}\n",
    )
    arm = _write(
        tmp_path / "exp" / "arm.yaml", "base: ../train/bg.yaml\ndiscriminator_overrides: {history: 8}\n"
    )
    assert config_kind(arm) == "gail"  # the kind comes from the base
    gail = GailTrainConfig.from_yaml(arm)
    assert gail.discriminator_overrides == {"augment": False, "history": 8}
    assert (gail.discriminator_config().augment, gail.discriminator_config().history) == (False, 8)
    assert "base" not in resolve_config(arm)


def test_an_overlay_key_that_is_no_field_is_an_error_naming_it_and_its_file(tmp_path):
    _write(tmp_path / "base.yaml", "data: [a]\nout: o\n")
    typo = _write(tmp_path / "typo.yaml", "base: base.yaml\nstepz: 3\n")
    with pytest.raises(
        ValueError, match=r"typo\.yaml: unknown fields \['stepz'\] \(not fields of TrainConfig\)"
    ):
        TrainConfig.from_yaml(typo)
    _write(tmp_path / "gail.yaml", "kind: gail\ndata: [a]\nout: o\n")
    nested = _write(tmp_path / "nested.yaml", "base: gail.yaml\ndiscriminator_overrides: {histroy: 8}\n")
    with pytest.raises(ValueError, match="histroy"):  # the nested config names its own unknown fields
        GailTrainConfig.from_yaml(nested)
    switch = _write(tmp_path / "switch.yaml", "base: base.yaml\nkind: gail\n")
    with pytest.raises(ValueError, match=r"switch\.yaml: kind 'gail', but its base is kind 'bc'"):
        config_kind(switch)


def test_a_missing_base_and_a_cycle_of_bases_are_errors(tmp_path):
    orphan = _write(tmp_path / "exp" / "orphan.yaml", "base: ../train/gone.yaml\nout: o\n")
    with pytest.raises(FileNotFoundError, match=r"orphan\.yaml: base .*train/gone\.yaml does not exist"):
        TrainConfig.from_yaml(orphan)
    with pytest.raises(FileNotFoundError, match="no such config file"):
        TrainConfig.from_yaml(tmp_path / "nowhere.yaml")
    _write(tmp_path / "a.yaml", "base: b.yaml\ndata: [x]\n")
    _write(tmp_path / "b.yaml", "base: a.yaml\nout: o\n")
    with pytest.raises(ValueError, match=r"cycle \(.*a\.yaml -> .*b\.yaml -> .*a\.yaml\)"):
        TrainConfig.from_yaml(tmp_path / "a.yaml")
    own = _write(tmp_path / "own.yaml", "base: own.yaml\n")
    with pytest.raises(ValueError, match="cycle"):
        config_kind(own)
