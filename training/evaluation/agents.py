"""Solvers of known quality, for labelled evaluation-model data: the expert, noisier experts, deliberate failures.

The paper trained its evaluation models on human-rated human episodes and checked them on agents of
every quality, "from near-random agents up to human demonstrators". Without raters, the task checks label
episodes, and these solvers supply both classes:

- `scripted`: the expert scripted solver with its default human-like noise;
- `noisy-P`: the same expert with DART perturbations started with probability P per step and lasting
  longer (more timeouts, more wrong grabs);
- `wrong-object`: the expert carrying out the instruction on a different thing of the room (a purposeful
  failure that looks like a success unless the model reads the instruction);
- `random`: random keys and mouse (`sim.players.RandomPlayer`);
- `idle`: does nothing;
- `default` or a checkpoint directory: a trained agent (`training.policies.load_policy`), for scoring the
  evaluation model on agent rollouts as the paper did.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np

from sim.scripted import ScriptedSolver

SOLVER_AGENTS = ("scripted", "noisy-0.3", "noisy-0.6", "noisy-0.9", "wrong-object", "random", "idle")
"""Scripted solvers `make_agent` accepts (besides trained policies: see `is_agent`)."""


def is_agent(name: str) -> bool:
    """Returns whether `make_agent` accepts `name`: a SOLVER_AGENTS name, "default" or a checkpoint directory."""
    return name in SOLVER_AGENTS or name == "default" or os.path.isdir(name)


def make_agent(name: str, rng: np.random.Generator):
    """Returns the solver player called `name` (see `is_agent`)."""
    from sim.players import IdlePlayer, RandomPlayer
    from sim.scripted.config import SolverConfig

    if name == "scripted":
        return ScriptedSolver(rng)
    if name.startswith("noisy-") and name in SOLVER_AGENTS:
        p = float(name.removeprefix("noisy-"))
        player = ScriptedSolver(rng, SolverConfig(noise_probability=p, noise_steps=(6, 24), noise_look=1.0))
        player.name = name
        return player
    if name == "wrong-object":
        return WrongObjectSolver(rng)
    if name == "random":
        return RandomPlayer(rng)
    if name == "idle":
        return IdlePlayer()
    if name == "default" or os.path.isdir(name):
        from training.policies import load_policy

        return load_policy(name, seed=int(rng.integers(2**31 - 1)))
    raise ValueError(
        f"solver agent {name!r}; allowed: {', '.join(SOLVER_AGENTS)}, default or a checkpoint directory"
    )


class WrongObjectSolver(ScriptedSolver):
    """The expert solver, but every instruction it hears is about another thing of the same room."""

    name = "wrong-object"

    def act(self, observation, scene):
        """Returns the expert's action for the swapped instruction."""
        self._scene = scene
        return super().act(observation, scene)

    def instruct(self, instruction) -> None:
        """Starts on `instruction` with its target replaced by a different object or piece of furniture."""
        super().instruct(swap_target(instruction, getattr(self, "_scene", None), self.rng))


def swap_target(instruction, scene, rng: np.random.Generator):
    """Returns the instruction with its target another thing of the scene (unchanged if there is none)."""
    from sim.instructions import Ref

    target = instruction.target
    if scene is None or target is None or target.category not in ("object", "furniture"):
        return instruction
    pool = scene.objects if target.category == "object" else scene.furniture
    others = [e for e in pool if (e.type, e.colour) != (target.type, target.colour) and e.type != target.type]
    if not others:
        others = [e for e in pool if (e.type, e.colour) != (target.type, target.colour)]
    if not others:
        return instruction
    other = others[int(rng.integers(len(others)))]
    return dataclasses.replace(instruction, target=Ref(target.category, type=other.type, colour=other.colour))
