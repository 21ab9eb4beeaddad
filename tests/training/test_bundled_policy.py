"""The bundled policy (`training/policies/default/`, what `make play` and `playroom serve` use by default):
its weights are the ones its provenance names, it loads within the 50 MB budget, and it plays a real
Playroom deterministically. Skipped while no checkpoint is bundled."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from sim import Playroom, SimConfig
from training.agent.policy import file_sha256
from training.policies import default_dir, load_policy

BUNDLED = default_dir() / "model.safetensors"
pytestmark = pytest.mark.skipif(
    not BUNDLED.is_file(), reason="no policy is bundled in training/policies/default"
)


def test_the_bundled_weights_are_the_ones_its_provenance_names():
    provenance = json.loads((default_dir() / "provenance.json").read_text(encoding="utf-8"))
    assert provenance["weights_sha256"] == file_sha256(BUNDLED)
    assert BUNDLED.stat().st_size <= 50e6
    assert provenance["step"] > 0 and provenance["train_config"]["data"]


def test_the_bundled_policy_plays_deterministically():
    world = Playroom(SimConfig(rendered_roles=("solver",)))

    def play(seed: int) -> list:
        obs = world.reset(seed=4)
        policy = load_policy("default", seed=seed)
        actions = []
        for t in range(40):
            heard = "go to the bed" if t == 3 else ""
            observation = replace(obs["solver"], heard=heard) if heard else obs["solver"]
            actions.append(policy.act(observation))
            obs = world.step({"solver": actions[-1]})
        return actions

    first = play(7)
    assert play(7) == first
    assert any(a.move or a.look != (0.0, 0.0) for a in first), "the bundled policy never acted in 40 steps"


SETTER = default_dir("setter") / "model.safetensors"


@pytest.mark.skipif(not SETTER.is_file(), reason="no setter is bundled in training/policies/default_setter")
def test_the_bundled_setter_is_what_its_provenance_names_and_sets_deterministically():
    from sim.prompts import PROMPTS, cue
    from training.policies import trained_prompts

    provenance = json.loads((default_dir("setter") / "provenance.json").read_text(encoding="utf-8"))
    assert provenance["weights_sha256"] == file_sha256(SETTER) and provenance["role"] == "setter"
    assert SETTER.stat().st_size <= 50e6 and provenance["train_config"]["role"] == "setter"
    prompts = trained_prompts("default", "setter")
    assert prompts and set(prompts) <= set(PROMPTS)
    world = Playroom(SimConfig(rendered_roles=("setter",)))

    def play(seed: int) -> list:
        obs = world.reset(seed=4)
        setter = load_policy("default", seed=seed, role="setter")
        setter.reset(prompt=cue("lift").text)
        actions = []
        for _ in range(40):
            actions.append(setter.act(obs["setter"]))
            obs = world.step({"setter": actions[-1]})
        return actions

    first = play(7)
    assert play(7) == first
    assert any(a.move or a.look != (0.0, 0.0) for a in first), "the bundled setter never acted in 40 steps"
