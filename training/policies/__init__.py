"""Trained policies shipped with Playroom, and how a `--solver`/`--policy` name becomes a player.

`default` is the bundled checkpoint of a role: `training/policies/default/` plays the solver and
`training/policies/default_setter/` the setter (safetensors weights and the resolved agent config each); any
other value is a directory written by `playroom train` (`RUN/checkpoints/step-N` or a `Policy.save`
directory), which plays whichever role it is given (the agent is setter when its prompt is non-empty).
Loading imports torch, so callers import this module only when a trained policy is asked for.
"""

from __future__ import annotations

from functools import cache, lru_cache
from importlib import resources
from pathlib import Path

DEFAULT = "default"
ROLES = ("solver", "setter")
_BUNDLED = {"solver": "default", "setter": "default_setter"}


def default_dir(role: str = "solver") -> Path:
    """Returns the directory of the bundled policy of a role."""
    if role not in ROLES:
        raise ValueError(f"role: {role!r}; allowed: {', '.join(ROLES)}")
    return Path(str(resources.files("training").joinpath("policies", _BUNDLED[role])))


def has_default(role: str = "solver") -> bool:
    """Returns whether a trained policy for `role` is bundled."""
    return (default_dir(role) / "model.safetensors").is_file()


def policy_dir(name: str, role: str = "solver") -> Path:
    """Returns the checkpoint directory a policy name (for a role) or path refers to, or raises ValueError."""
    path = default_dir(role) if name == DEFAULT else Path(name)
    if not (path / "model.safetensors").is_file() or not (path / "config.json").is_file():
        what = f"the bundled {role} policy" if name == DEFAULT else f"{name!r}"
        raise ValueError(
            f"{what}: no model.safetensors + config.json in {path}; pass a checkpoint directory written by "
            "`playroom train` (or Policy.save)"
        )
    return path


def load_policy(name: str, seed: int = 0, role: str = "solver"):
    """Returns a fresh `training.agent.policy.Policy` (its own memory and sampler) for a name or directory.

    `role` picks which bundled checkpoint `default` means; a setter still needs `Policy.reset(prompt=...)`.
    The weights are read once per process (again when the file changes) and shared by every policy made
    from them, so `training.agent.policy.act_batch` can step those policies together.
    """
    from training.agent.policy import Policy

    directory = policy_dir(name, role).resolve()
    weights = (directory / "model.safetensors").stat()
    # Keyed by the weights file's stamp too: a directory rewritten in place (the GAIL probe actor saves
    # each new agent version into one directory) must not go on playing the first version it loaded.
    agent, sha = _agent(str(directory), (weights.st_mtime_ns, weights.st_size, weights.st_ino))
    return Policy(agent, checkpoint_sha256=sha, seed=seed)


def load_player(name: str, seed: int = 0, role: str = "solver"):
    """Returns `load_policy(name, seed, role)` acting at the rate it was trained at: a checkpoint that records
    an action repeat above 1 (a GAIL agent's 15 Hz, `training.rl.action_repeat`) holds each action that many
    steps; any other is the policy itself."""
    from training.rl.action_repeat import at_trained_rate

    return at_trained_rate(load_policy(name, seed=seed, role=role), policy_dir(name, role))


def trained_prompts(name: str, role: str = "setter") -> tuple[str, ...] | None:
    """Returns the prompts (`sim.prompts.PROMPTS` keys) a policy was trained on, when its
    `provenance.json` names them (`tools/bundle_policy.py --prompts`); None when it does not say."""
    provenance = policy_dir(name, role) / "provenance.json"
    try:
        stamp = provenance.stat().st_mtime_ns
    except FileNotFoundError:
        return None
    return _provenance_prompts(str(provenance), stamp)


@cache
def _provenance_prompts(path: str, stamp: int) -> tuple[str, ...] | None:
    """Reads a policy's trained prompts once per version of the file (a server asks at every episode)."""
    import json

    prompts = json.loads(Path(path).read_text(encoding="utf-8")).get("prompts")
    return tuple(prompts) if prompts else None


@lru_cache(maxsize=4)
def _agent(directory: str, stamp: tuple[int, int, int]):
    """Reads a checkpoint once per version of its weights file (the few newest stay in memory)."""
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
