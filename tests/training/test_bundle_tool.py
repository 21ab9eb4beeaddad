"""`tools/bundle_policy.py`: what it copies and the provenance it writes, including the lineage of a run
that fine-tuned another policy (a second stage replaces the directory it started from)."""

from __future__ import annotations

import json

import torch
from tools_testlib import load_tool

from training.agent.configuration import make_config
from training.agent.modeling import Agent
from training.agent.policy import file_sha256, save_agent
from training.agent.trainer import TrainConfig, train
from training.generate import GenerateConfig, generate, session_of


def _tool():
    return load_tool("bundle_policy")


def test_a_fine_tuned_run_is_bundled_with_the_weights_and_provenance_it_started_from(tmp_path):
    generate(GenerateConfig(out=str(tmp_path / "demos"), episodes=1, seed=0, prompts=("go",)), progress=False)
    torch.manual_seed(3)
    source = tmp_path / "stage1"
    save_agent(Agent(make_config("tiny", "B.A")), source)
    (source / "provenance.json").write_text(json.dumps({"step": 17, "note": "stage 1"}), encoding="utf-8")
    source_sha = file_sha256(source / "model.safetensors")
    run = tmp_path / "stage2"
    train(
        TrainConfig(
            data=(str(tmp_path / "demos" / session_of(0)),), out=str(run), preset="tiny", steps=2,
            batch_size=2, unroll=8, checkpoint_every=2, log_every=1, init_from=str(source),
        )
    )  # fmt: skip
    dest = tmp_path / "bundled"
    # The second stage lands where it started from: the lineage must be read before the copy.
    assert _tool().main([str(run / "checkpoints" / "step_00000002"), "--dest", str(source)]) == 0
    provenance = json.loads((source / "provenance.json").read_text(encoding="utf-8"))
    assert provenance["step"] == 2 and provenance["train_config"]["init_from"] == str(source)
    assert provenance["weights_sha256"] == file_sha256(source / "model.safetensors") != source_sha
    assert provenance["init_from_weights_sha256"] == source_sha
    assert provenance["init_from_provenance"] == {"step": 17, "note": "stage 1"}
    assert provenance["frames"] == 2 * 2 * 8 and provenance["train_seconds"] > 0
    assert provenance["data"] == {"directories": [str(tmp_path / "demos" / session_of(0))], "count": 1}
    assert provenance["precision"] in ("fp32", "bf16")
    # A run from scratch has no lineage.
    train(
        TrainConfig(
            data=(str(tmp_path / "demos" / session_of(0)),), out=str(tmp_path / "scratch"), preset="tiny",
            steps=1, batch_size=2, unroll=8, checkpoint_every=1, log_every=1,
        )
    )  # fmt: skip
    assert (
        _tool().main([str(tmp_path / "scratch" / "checkpoints" / "step_00000001"), "--dest", str(dest)]) == 0
    )
    scratch = json.loads((dest / "provenance.json").read_text(encoding="utf-8"))
    assert "init_from_weights_sha256" not in scratch and "init_from_provenance" not in scratch
    assert (dest / "config.json").is_file() and scratch["role"] == "solver"
