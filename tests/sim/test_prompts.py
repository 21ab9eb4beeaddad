"""Tests for the setter's cues (`sim.prompts`)."""

from __future__ import annotations

import numpy as np
import pytest

from sim import prompts
from sim.instructions import INSTRUCTION_KINDS


def test_tables_match_the_paper():
    assert len(prompts.PROMPTS) == 18 and len(prompts.MODIFIERS) == 10
    assert len(prompts.EPISODES) == 49
    assert (
        sum(c for _, _, c in prompts.EPISODES) == 589_629
    )  # the table sums to this; the paper trains on a 548K-episode subset
    assert prompts.PROMPTS["lift"] == "Ask the other player to lift something"
    assert ("lift", None, 49263) in prompts.EPISODES


def test_every_prompt_is_its_own_instruction_kind_and_all_but_freestyle_are_judged():
    assert set(prompts.PROMPT_KINDS.values()) == set(INSTRUCTION_KINDS)
    assert len(set(prompts.PROMPT_KINDS.values())) == 18
    assert prompts.judgeable("lift") and prompts.judgeable("arrange")
    assert [p for p in prompts.PROMPTS if not prompts.judgeable(p)] == ["freestyle activity"]
    assert prompts.JUDGED_BY["freestyle activity"] == "people"
    with pytest.raises(ValueError, match="prompt"):
        prompts.judgeable("dance")


def test_only_the_text_of_two_things_in_a_row_is_ours():
    assert [p for p, source in prompts.TEXT_FROM.items() if source == "ours"] == ["do two things in a row"]


def test_cue_text():
    choice = prompts.cue("lift", "refer to objects by colour")
    assert choice.text == "Ask the other player to lift something. Try to refer to objects by colour."
    assert choice.kind == "lift"
    assert prompts.cue("go").text == "Ask the other player to go somewhere."
    with pytest.raises(ValueError, match="modifier"):
        prompts.cue("go", "sing")
    with pytest.raises(ValueError, match="PromptChoice.prompt"):
        prompts.PromptChoice("sing", None, "")


def test_a_cue_is_read_back_from_its_text():
    for prompt, modifier, _ in prompts.EPISODES:
        choice = prompts.cue(prompt, modifier)
        assert prompts.cue_from_text(choice.text) == choice
        shown = " / ".join(t for t in (prompts.PROMPTS[prompt], prompts.MODIFIERS.get(modifier, "")) if t)
        assert prompts.cue_from_text(shown.upper()) == choice  # as a viewer shows it, any case
    assert prompts.cue_from_text("Ask the other player to lift something red") is None
    assert prompts.cue_from_text("lift the duck") is None and prompts.cue_from_text("") is None


def test_sampling_is_seeded_and_follows_the_weights():
    draws = [prompts.sample_prompt(np.random.default_rng(1)) for _ in range(2)]
    assert draws[0] == draws[1]
    rng = np.random.default_rng(0)
    sample = [prompts.sample_prompt(rng, judgeable_only=True) for _ in range(4000)]
    assert all(prompts.judgeable(c.prompt) for c in sample)
    pool = prompts.combinations(judgeable_only=True)
    total = sum(c for _, _, c in pool)
    lift_alone = sum(c.prompt == "lift" and c.modifier is None for c in sample) / len(sample)
    assert abs(lift_alone - 49263 / total) < 0.02
    everything = [prompts.sample_prompt(rng) for _ in range(4000)]  # the default: all 18, the paper's weights
    assert {c.prompt for c in everything} == set(prompts.PROMPTS)
    freestyle = sum(c.prompt == "freestyle activity" for c in everything) / len(everything)
    assert abs(freestyle - 14582 / 589_629) < 0.01


def test_sampling_a_subset_of_prompts():
    rng = np.random.default_rng(0)
    assert {prompts.sample_prompt(rng, prompts=("count",)).prompt for _ in range(50)} == {"count"}
    assert prompts.sample_prompt(rng, prompts=("arrange",)).prompt == "arrange"
    with pytest.raises(ValueError, match="prompts"):
        prompts.sample_prompt(rng, judgeable_only=True, prompts=("freestyle activity",))
    with pytest.raises(ValueError, match="rng"):
        prompts.sample_prompt(0)


def test_a_cue_is_also_read_from_its_names():
    assert prompts.cue_from_text("count") == prompts.cue("count")
    assert prompts.cue_from_text("Go.") == prompts.cue("go")
    lift = prompts.cue("lift", "refer to objects by colour")
    assert prompts.cue_from_text("lift refer to objects by colour") == lift
    assert prompts.cue_from_text("juggle") is None
