"""How often a solver speaks after a question: what a person in a live session sees, and the probes do not
(they end at the first word).

    python tools/answer_repeats.py CHECKPOINT_OR_default [--episodes-per-kind 4] [--steps 300] [--seed 99] \
        [--hold-repeats]

Plays probe rooms of the existence, colour and count questions (the paper's fixed wording) with the solver,
for `--steps` steps after the question, and prints JSON: utterances per episode and the first three.
`--hold-repeats` plays the solver as live sessions do (`Policy.say_repeats` off, `ServerConfig.repeat_utterances`).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

KINDS = ("existence", "colour", "count")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("solver", help="default or a checkpoint directory")
    parser.add_argument("--episodes-per-kind", type=int, default=4)
    parser.add_argument("--steps", type=int, default=300, help="steps played after the question")
    parser.add_argument("--seed", type=int, default=99)
    parser.add_argument("--hold-repeats", action="store_true", help="as live sessions play (repeats held)")
    args = parser.parse_args(argv)
    from sim import Playroom, SimConfig
    from sim.phrasing import fixed_wording
    from sim.players import SayAt
    from sim.tasks import make_probe
    from training.policies import load_policy
    from training.rollout import EpisodeRun

    world = Playroom(SimConfig(rendered_roles=("solver",)))
    episodes = []
    for k, kind in enumerate(KINDS):
        for i in range(args.episodes_per_kind):
            rng = np.random.default_rng([args.seed, k, i])
            spec, task = make_probe(kind, rng)
            text = fixed_wording(task.instruction)
            observations = world.reset(spec)
            solver = load_policy(args.solver, seed=i)
            solver.say_repeats = not args.hold_repeats
            run = EpisodeRun(world, task.delay_steps + args.steps, None, observations=observations)
            run.play({"setter": SayAt(text, task.delay_steps), "solver": solver})
            said = [t for _, who, t in world.transcript if who == "solver"]
            episodes.append({"kind": kind, "instruction": text, "utterances": len(said), "first": said[:3]})
    mean = float(np.mean([e["utterances"] for e in episodes]))
    result = {"solver": args.solver, "hold_repeats": args.hold_repeats, "mean_utterances": mean}
    print(json.dumps(result | {"episodes": episodes}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
