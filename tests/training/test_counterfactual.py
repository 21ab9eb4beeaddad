"""`playroom eval counterfactual`: the reward model reruns over a recorded episode with an altered
instruction; both traces agree until the setter speaks and differ after, and the plot is a real PNG."""

from __future__ import annotations

import json

import cv2
import pytest
import torch

from playroom_cli.main import main
from recordings.reader import SessionReader
from training.generate import GenerateConfig, generate, session_of
from training.rl.counterfactual import solver_inputs
from training.rl.discriminator import Discriminator, save_discriminator
from training.rl.discriminator_config import DISCRIMINATOR_PRESETS


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    root = tmp_path_factory.mktemp("cf_demos")
    generate(
        GenerateConfig(out=str(root), episodes=1, seed=0, prompts=("lift",), max_seconds=10), progress=False
    )
    return next(iter(SessionReader(root / session_of(0))))


def test_counterfactual_traces_split_where_the_instruction_is_heard(episode, tmp_path, capsys):
    torch.manual_seed(0)
    save_discriminator(Discriminator(DISCRIMINATOR_PRESETS["tiny"]), tmp_path / "rm")
    png = tmp_path / "traces.png"
    argv = ["eval", "counterfactual", str(episode.path), "--instruction", "lift the red robot"]
    assert main(argv + ["--reward-model", str(tmp_path / "rm"), "--out", str(png)]) == 0
    traces = json.loads(capsys.readouterr().out)
    assert traces["steps"] == len(episode) == len(traces["reward"]) == len(traces["counterfactual_reward"])
    assert traces["instruction"] and traces["counterfactual_instruction"] == "lift the red robot"
    heard = (solver_inputs(episode, None)[0].other != 0).any(-1)[0]  # (N,): the solver has heard something
    spoken = int(heard.nonzero()[0, 0])
    assert traces["reward"][:spoken] == traces["counterfactual_reward"][:spoken]
    assert traces["reward"][spoken:] != traces["counterfactual_reward"][spoken:]
    image = cv2.imread(str(png))
    assert image is not None and image.shape == (360, 960, 3)


def test_a_bad_reward_model_directory_is_a_clear_error(episode, tmp_path, capsys):
    argv = [
        "eval",
        "counterfactual",
        str(episode.path),
        "--instruction",
        "x",
        "--reward-model",
        str(tmp_path),
    ]
    assert main(argv) == 2
    assert "model.safetensors" in capsys.readouterr().err
