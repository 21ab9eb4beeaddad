"""The server's players: the policy that plays the agent's role, and the prompts a human setter draws."""

from __future__ import annotations

import csv
import io
from importlib import resources

import numpy as np

from recordings import protocol
from sim.config import SimConfig
from training.rollout import IdlePlayer, RandomPlayer, role_info


def make_player(policy: str, role: str, rng: np.random.Generator, sim_config: SimConfig):
    """Returns a fresh player of `policy` for `role` (call once per episode)."""
    if policy == "random":
        return RandomPlayer(rng)
    if policy == "idle":
        return IdlePlayer()
    if role == "solver":
        from sim.scripted import ScriptedSolver

        return ScriptedSolver(rng, sim_config=sim_config)
    # The scripted setter lands with the language games; until then the agent setter waits.
    import sim.scripted

    setter = getattr(sim.scripted, "ScriptedSetter", None)
    return setter(rng) if setter is not None else IdlePlayer()


def player_info(player: object, policy: str) -> protocol.RoleInfo:
    """Returns who plays a role for the episode header."""
    return role_info(player, kind="policy" if policy not in ("scripted", "random", "idle") else "scripted")


HUMAN = protocol.RoleInfo(kind="human", name="live")


def _tsv(name: str) -> list[tuple[str, str]]:
    text = resources.files("sim").joinpath("data", name).read_text(encoding="utf-8")
    rows = list(csv.reader(io.StringIO(text), delimiter="\t"))
    return [(r[0], r[1]) for r in rows[1:] if len(r) >= 2]


def draw_prompt(rng: np.random.Generator) -> tuple[str, str]:
    """Returns a language-game (prompt, modifier) for a human setter (paper, appendix "Prompts")."""
    prompts, modifiers = _tsv("prompts.tsv"), _tsv("modifiers.tsv")
    prompt = prompts[int(rng.integers(len(prompts)))][1]
    # About half the paper's episodes carry a modifier.
    modifier = modifiers[int(rng.integers(len(modifiers)))][1] if modifiers and rng.random() < 0.5 else ""
    return prompt, modifier
