"""Trained policies shipped with Playroom, and how a `--solver`/`--policy` name becomes a player.

`default` is the bundled checkpoint in `training/policies/default/` (safetensors weights and the resolved
agent config); any other value is a directory written by `playroom train` (`RUN/checkpoints/step-N` or a
`Policy.save` directory). Loading imports torch, so callers import this module only when a trained
policy is asked for.
"""

from __future__ import annotations

from functools import cache
from importlib import resources
from pathlib import Path

DEFAULT = "default"


def default_dir() -> Path:
    """Returns the directory of the bundled policy."""
    return Path(str(resources.files("training").joinpath("policies", "default")))


def policy_dir(name: str) -> Path:
    """Returns the checkpoint directory a policy name or path refers to, or raises ValueError."""
    path = default_dir() if name == DEFAULT else Path(name)
    if not (path / "model.safetensors").is_file() or not (path / "config.json").is_file():
        what = "the bundled policy" if name == DEFAULT else f"{name!r}"
        raise ValueError(
            f"{what}: no model.safetensors + config.json in {path}; pass a checkpoint directory written by "
            "`playroom train` (or Policy.save)"
        )
    return path


def load_policy(name: str, seed: int = 0):
    """Returns a fresh `training.agent.policy.Policy` (its own memory and sampler) for a name or directory.

    The weights are read once per process and shared by every policy made from them.
    """
    from training.agent.policy import Policy

    agent, sha = _agent(str(policy_dir(name).resolve()))
    return Policy(agent, checkpoint_sha256=sha, seed=seed)


@cache
def _agent(directory: str):
    from training.agent.policy import load_agent

    agent, sha = load_agent(directory)
    agent.eval()
    return agent, sha


def load_reward_trace(directory: str):
    """Returns a fresh `training.rl.reward_trace.RewardTrace` over the reward model saved in `directory`
    (`training.rl.discriminator.save_discriminator`); the weights are read once per process."""
    from training.rl.reward_trace import RewardTrace

    return RewardTrace(_reward_model(str(Path(directory).resolve())))


@cache
def _reward_model(directory: str):
    from training.rl.discriminator import RewardModel

    return RewardModel.load(directory)
