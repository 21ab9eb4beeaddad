"""The server's players: the policy that plays the agent's role, and the prompts a human setter draws."""

from __future__ import annotations

import numpy as np

from recordings import protocol
from sim.config import SimConfig
from sim.prompts import MODIFIERS, PROMPTS, sample_prompt
from sim.scripted import ScriptedSetter, ScriptedSolver
from training.rollout import IdlePlayer, RandomPlayer, role_info


def make_player(policy: str, role: str, rng: np.random.Generator, sim_config: SimConfig):
    """Returns a fresh player of `policy` for `role` (call once per episode).

    A trained policy plays the solver; the agent setter stays scripted until a setter policy is trained.
    An agent setter gets a language-game prompt drawn with the paper's weights among the prompts a
    program can judge; its text is the player's `prompt_text`, which the episode header records.
    """
    if policy == "random":
        return RandomPlayer(rng)
    if policy == "idle":
        return IdlePlayer()
    if policy not in ("scripted", "random", "idle") and role == "solver":  # "default" or a checkpoint dir
        from training.policies import load_policy

        return load_policy(policy, seed=int(rng.integers(2**31 - 1)))
    if role == "solver":
        return ScriptedSolver(rng, sim_config=sim_config)
    setter = ScriptedSetter(rng, sim_config=sim_config)
    choice = sample_prompt(rng, judgeable_only=True)
    setter.reset(choice.prompt, choice.modifier)
    setter.prompt_text = choice.text
    return setter


def player_info(player: object, policy: str) -> protocol.RoleInfo:
    """Returns who plays a role for the episode header."""
    return role_info(player, kind="policy" if policy not in ("scripted", "random", "idle") else "scripted")


HUMAN = protocol.RoleInfo(kind="human", name="live")


def draw_prompt(rng: np.random.Generator) -> tuple[str, str]:
    """Returns a language-game (prompt text, modifier text) for a human setter, with the paper's weights.

    Every prompt may be drawn (a human can judge what a program cannot), weighted by the paper's
    per-combination episode counts (`sim.prompts`).
    """
    choice = sample_prompt(rng, judgeable_only=False)
    return PROMPTS[choice.prompt], MODIFIERS[choice.modifier] if choice.modifier else ""
