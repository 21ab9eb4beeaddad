"""`RewardTrace`: the live, step-by-step reward a server publishes equals the reward model rerun over the
recorded episode (`training.rl.counterfactual.solver_inputs`), the solver's own words smeared included."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from recordings.reader import SessionReader
from recordings.unroll import load_trajectory
from training.generate import GenerateConfig, generate, session_of
from training.policies import load_reward_trace
from training.rl.counterfactual import solver_inputs
from training.rl.discriminator import Discriminator, RewardModel, save_discriminator
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    root = tmp_path_factory.mktemp("trace_demos")
    config = GenerateConfig(
        out=str(root), episodes=1, seed=2, prompts=("question about colour",), max_seconds=20
    )
    generate(config, progress=False)
    return next(iter(SessionReader(root / session_of(0))))


def test_the_live_trace_equals_the_rerun_over_the_recording(episode, tmp_path):
    torch.manual_seed(0)
    save_discriminator(Discriminator(DISCRIMINATOR_PRESETS["tiny"]), tmp_path / "rm")
    traj = load_trajectory(episode, "solver")  # raw: the solver's utterances whole, at the step it spoke
    assert any(traj.word) and any(traj.heard), "the demo needs the setter to ask and the solver to answer"
    trace = load_reward_trace(str(tmp_path / "rm"))
    live = [trace.step(traj.frames[t], traj.heard[t], traj.word[t]) for t in range(len(traj))]
    rerun = RewardModel.load(tmp_path / "rm").rewards(solver_inputs(episode, None)[0])[0]
    torch.testing.assert_close(torch.tensor(live), rerun, rtol=1e-4, atol=1e-5)
    assert all(math.isfinite(r) and r > 0 for r in live)  # softplus of the logit

    trace.reset()  # a new episode starts from an empty buffer: the same first rewards again
    again = [trace.step(traj.frames[t], traj.heard[t], traj.word[t]) for t in range(5)]
    assert again == live[:5]


def test_a_non_finite_reward_is_an_error(tmp_path):
    model = Discriminator(DISCRIMINATOR_PRESETS["tiny"])
    with torch.no_grad():
        for p in model.parameters():
            p.fill_(math.nan)
    save_discriminator(model, tmp_path / "nan")
    trace = load_reward_trace(str(tmp_path / "nan"))
    with pytest.raises(FloatingPointError, match="non-finite reward"):
        trace.step(np.zeros((72, 96, 3), np.uint8))
