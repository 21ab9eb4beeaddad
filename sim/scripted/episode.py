"""`play_episode`: one language game between a setter and a solver, step by step, until judged."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.episode_run import EpisodeRun
from sim.players import SayAt
from sim.room_spec import RoomSpec
from sim.scripted import bindings


@dataclass(frozen=True)
class EpisodeResult:
    """How an episode went."""

    steps: int
    """Observation steps played."""
    verdict: object | None
    """The judge's last verdict (`sim.tasks.Verdict`), or None if nothing judged the episode."""
    transcript: tuple[tuple[int, str, str], ...]
    """Every utterance as (step, role, text)."""
    instruction: object | None = None
    """The instruction given (`sim.instructions.Instruction`), if any."""

    @property
    def success(self) -> bool:
        """Returns whether the episode was judged a win."""
        return self.verdict is not None and self.verdict.success is True


def play_episode(
    world,
    setter,
    solver,
    max_steps: int,
    task=None,
    *,
    room: RoomSpec | None = None,
    seed: int | None = None,
    words: str | None = None,
) -> EpisodeResult:
    """Plays setter and solver in `world` until the verdict is done or `max_steps` have passed (the loop is
    `sim.episode_run.EpisodeRun`'s).

    The world is reset to `room` (or the room of `seed`); both players are reset by the caller. The judge
    is `task` when given (a probe: `setter` may then be None, and the task's instruction text is said at
    its `delay_steps`, or `words` in its place), else the setter's own `verdict`. Deterministic given the players' generators.
    """
    if setter is None and task is None:
        raise ValueError("play_episode: give a setter, a task, or both")
    observations = world.reset(room, seed=seed)
    if setter is None:
        words = (
            words
            or task.instruction.text
            or bindings.render(task.instruction, np.random.default_rng(0), None)
        )
        setter = SayAt(words, task.delay_steps)
    verdicts = [None]  # the judge's last verdict

    def judge(scene):
        # The setter's own judge appears once it has said its instruction (`ScriptedSetter.task`).
        check = task if task is not None else getattr(setter, "task", None)
        if check is None:
            return False, None, None
        verdict = verdicts[0] = check.check(scene)
        return verdict.done, verdict.success, verdict.reason

    run = EpisodeRun(world, max_steps, judge, observations=observations)
    run.play({"setter": setter, "solver": solver})
    instruction = task.instruction if task is not None else getattr(setter, "instruction", None)
    return EpisodeResult(world.step_count, verdicts[0], tuple(world.transcript), instruction)
