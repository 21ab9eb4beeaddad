"""AgentConfig: the paper's sizes, validation that says how to fix, presets that match their YAML files."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from training.agent.configuration import PAPER, PRESETS, VARIANTS, VOCAB_SIZE, AgentConfig, make_config

ROOT = Path(__file__).resolve().parents[2]


def test_paper_preset_has_the_appendix_sizes():
    assert PAPER.feature_map == (5, 6) and PAPER.visual_tokens == 30  # 6x5x256 from 96x72
    assert PAPER.tokens == 30 + 16 + 16 + 1 + 2 == 65
    assert (PAPER.cls_tokens + 1) * PAPER.d_model == 1536
    assert PAPER.core_size == 1024 + 1536
    assert PAPER.resnet_channels == (16, 32, 64, 128, 256)
    assert PAPER.resnet_pool == (False, True, True, True, True)
    assert (PAPER.mmt_layers, PAPER.mmt_heads, PAPER.d_model) == (8, 8, 512)
    assert (PAPER.language_weight, PAPER.motor_weight, PAPER.lm_weight, PAPER.ov_weight) == (50, 1, 1, 20)


def test_every_preset_keeps_the_30_token_map():
    for config in PRESETS.values():
        assert config.visual_tokens == 30


def test_vocab_size_matches_the_simulator_vocabulary():
    from sim import language

    assert VOCAB_SIZE == len(language.VOCAB) and language.PAD_ID == 0 and language.UNK_ID == 1


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"d_model": 100, "mmt_heads": 8}, "d_model"),
        ({"resnet_pool": (True,)}, "resnet_pool"),
        ({"stem_stride": 3}, "stem_stride"),
        ({"lm_weight": -1.0}, "lm_weight"),
        ({"mmt_layers": 0}, "mmt_layers"),
        ({"vision_input": "no"}, "vision_input"),
    ],
)
def test_bad_values_are_refused_naming_the_field(overrides, field):
    with pytest.raises(ValueError, match=f"AgentConfig.{field}"):
        replace(PAPER, **overrides)


def test_dict_round_trip_and_unknown_fields():
    for config in PRESETS.values():
        assert AgentConfig.from_dict(config.to_dict()) == config
    with pytest.raises(ValueError, match="unknown fields"):
        AgentConfig.from_dict({"d_modle": 3})


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_yaml_presets_agree_with_the_code(name):
    assert AgentConfig.from_yaml(ROOT / "configs" / "agent" / f"{name}.yaml") == PRESETS[name]


def test_yaml_preset_with_overrides(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text("preset: small\nvariant: B-no-vis\nlstm_hidden: 64\n")
    config = AgentConfig.from_yaml(path)
    assert config == make_config("small", "B-no-vis", lstm_hidden=64)
    assert not config.vision_input and config.lm_weight == 0 and config.ov_weight == 0


def test_variants_are_the_papers_agents():
    assert make_config("tiny", "B").lm_weight == 0 and make_config("tiny", "B").ov_weight == 0
    assert make_config("tiny", "B.A").ov_weight == 20
    assert not make_config("tiny", "B-no-lang").language_input
    assert set(VARIANTS) == {"B", "B.A", "B-no-vis", "B-no-lang"}
    with pytest.raises(ValueError, match="variant"):
        make_config("tiny", "BGR.A")
