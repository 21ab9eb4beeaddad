"""The server's players: the policy that plays the agent's role, and the prompts a human setter draws."""

from __future__ import annotations

import numpy as np

from recordings import protocol
from recordings.capture import role_info
from sim.config import SimConfig
from sim.players import IdlePlayer, RandomPlayer
from sim.prompts import MODIFIERS, PROMPTS, PromptChoice, cue_from_text, sample_prompt
from sim.scripted import ScriptedSetter, ScriptedSolver


def make_player(
    policy: str,
    role: str,
    rng: np.random.Generator,
    sim_config: SimConfig,
    prompt: str = "",
    prompts: tuple[str, ...] | None = None,
    say_repeats: bool = True,
):
    """Returns a fresh player of `policy` for `role` (call once per episode).

    "default" is the bundled policy of the role (`training.policies`), a directory a trained checkpoint.
    An agent setter plays `prompt` when one is given (a scripted setter only a prompt it can read, see
    `sim.prompts.cue_from_text`), else a language-game prompt drawn with the paper's weights among
    `prompts` (None: the prompts a program can judge; a trained setter: among those it was trained on,
    when its provenance names them, and of those the ones in `prompts`); what it plays is its
    `prompt_text`, which the episode header records. A trained player says repeats only with `say_repeats`
    (`Policy.say_repeats`).
    """
    if policy == "random":
        return RandomPlayer(rng)
    if policy == "idle":
        return IdlePlayer()
    trained = policy not in ("scripted", "random", "idle")  # "default" or a checkpoint dir
    if role == "solver":
        if trained:
            from training.policies import load_player

            # A checkpoint trained to hold each action n steps (a GAIL agent's 15 Hz) plays so, as in the probes.
            solver = load_player(policy, seed=int(rng.integers(2**31 - 1)))
            solver.say_repeats = say_repeats
            return solver
        return ScriptedSolver(rng, sim_config=sim_config)
    if trained:
        from training.policies import load_policy, trained_prompts

        pool = trained_prompts(policy, "setter")
        if prompts is not None:
            pool = tuple(p for p in (pool or prompts) if p in prompts) or prompts
        text = agent_prompt(prompt).text if prompt else sample_prompt(rng, True, pool).text
        setter = load_policy(policy, seed=int(rng.integers(2**31 - 1)), role="setter")
        setter.say_repeats = say_repeats
        setter.reset(prompt=text)
    else:
        choice = agent_prompt(prompt) if prompt else sample_prompt(rng, judgeable_only=True, prompts=prompts)
        setter = ScriptedSetter(rng, sim_config=sim_config)
        setter.reset(choice.prompt, choice.modifier)
        text = choice.text
    setter.prompt_text = text
    return setter


def agent_prompt(prompt: str) -> PromptChoice:
    """Returns the cue an agent setter plays for a requested prompt: its full text, or its name ("count",
    "go"), with a modifier after it; ValueError names the allowed prompts for anything else."""
    choice = cue_from_text(prompt)
    if choice is None:
        raise ValueError(
            f"NewEpisode.prompt: {prompt!r} is not a prompt an agent setter can play; use a prompt's name or "
            f"text, optionally followed by a modifier's: {', '.join(PROMPTS)}"
        )
    return choice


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
