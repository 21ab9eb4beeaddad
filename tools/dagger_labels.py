"""What the DAgger expert labels on an agent's own states: how often it has an instruction, a plan, a move,
a grab, in the online unrolls of one setter-replay actor (as `make dagger-vs-bc` trains on them).

    python tools/dagger_labels.py CHECKPOINT DATA [--unrolls 24] [--seed 11] [--demos 60] [--run-on]
        [--condense] [--answer-until-said] [--fetch watch] [--trace] [--json]

plays `--unrolls` unrolls of 50 agent steps at 30 Hz in one room, the agent from CHECKPOINT, the setters
replaying the first `--demos` episodes of DATA (a `playroom generate` directory), and prints the counts.
`--run-on` runs a replayed episode on past its recording with the setter silent
(`replay_ends_with_recording: false`, as `configs/experiments/dagger_from_w_runon.yaml`); without it an
episode ends with its recording, the default. `--condense` plays the solver as in the probes, its idle runs
condensed past their second step (`online_condense_noops: 2`), and counts only the steps an unroll
records. `--answer-until-said` has the expert label its answer until the agent has said it
(`dagger_answer_until_said: true`); `--fetch watch` has it keep the object it fetches in view and label a
grab whenever that object is the agent's grasp target (`dagger_fetch: watch`). `--trace` adds each
episode's instruction kind and the expert's skills in order with their steps (e.g. `_lift/fetch/navigate`
551, `_lift/fetch/grab` 90; `_lift/fetch/_watching` when watching): how far into its plan the agent's states
took it.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys

import numpy as np


def label_counts(unrolls: list[dict[str, np.ndarray]]) -> dict[str, int]:
    """Returns the steps, move labels (not no-op), grab labels and word labels (not PAD) of `unrolls`."""
    from training.agent.inputs import PAD_ID

    return {
        "steps": sum(len(u["expert_move"]) for u in unrolls),
        "move": sum(int((u["expert_move"] != 0).sum()) for u in unrolls),
        "grab": sum(int(u["expert_grab"].sum()) for u in unrolls),
        "word": sum(int((u["expert_word"] != PAD_ID).sum()) for u in unrolls),
    }


def skill_of(plan) -> str:
    """Returns the nested generator names of a scripted solver's running plan below its top (the top's own
    name where nothing runs below it; "-": no plan)."""
    names = []
    while plan is not None and hasattr(plan, "gi_code"):
        names.append(plan.gi_code.co_name)
        plan = plan.gi_yieldfrom
    return "/".join(names[1:] or names) or "-"


def runs(values: list[str]) -> list[list]:
    """Returns `values` as [value, count] runs, in order."""
    return [[value, len(list(run))] for value, run in itertools.groupby(values)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoint", help="an agent checkpoint directory")
    parser.add_argument("data", help="a `playroom generate` output directory (the setters replayed)")
    parser.add_argument("--unrolls", type=int, default=24)
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--demos", type=int, default=60, help="episodes of DATA to replay setters from")
    parser.add_argument(
        "--run-on", action="store_true", help="replayed episodes run on past their recordings, setter silent"
    )
    parser.add_argument(
        "--condense", action="store_true", help="the solver's idle runs condensed as in the probes"
    )
    parser.add_argument(
        "--answer-until-said",
        action="store_true",
        help="the expert labels its answer until the agent says it",
    )
    parser.add_argument(
        "--fetch",
        default="walk-then-aim",
        help="how the expert fetches: walk-then-aim (as the demonstrations) or watch",
    )
    parser.add_argument("--trace", action="store_true", help="each episode's expert skills in order")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)

    import torch

    from recordings.reader import SessionReader
    from training.agent.policy import load_agent
    from training.agent.trainer import session_dirs
    from training.rl.discriminator import Discriminator
    from training.rl.discriminator_config import DISCRIMINATOR_PRESETS
    from training.rl.interactive import ActorConfig, OnlineActor

    torch.set_num_threads(1)
    agent, _ = load_agent(args.checkpoint)
    demos = []
    for directory in session_dirs((args.data,)):
        demos.extend(SessionReader(directory))
        if len(demos) >= args.demos:
            break
    if not demos:
        print(f"{args.data}: no recorded episodes", file=sys.stderr)
        return 2
    config = ActorConfig(
        unroll=50,
        dagger=True,
        setter_replay=True,
        action_repeat=1,
        seed=args.seed,
        dagger_answers="word",
        replay_ends_with_recording=not args.run_on,
        condense_noops=2 if args.condense else None,
        dagger_answer_until_said=args.answer_until_said,
        dagger_fetch=args.fetch,
    )
    actor = OnlineActor(config, agent, Discriminator(DISCRIMINATOR_PRESETS["tiny"]), demos[: args.demos])
    room = actor.rooms[0]
    label, trace = room.expert.label, []  # (episode, instruction kind, skill) per agent step labelled

    def counted(observation, scene):
        out = label(observation, scene)  # the solver's state after this step's label
        solver = room.expert.solver
        kind = solver.instruction.kind if solver.instruction is not None else "-"
        skill = skill_of(solver._plan) if solver._plan is not None else ("done" if solver._started else "-")
        trace.append((actor.episodes, kind, skill))
        return out

    room.expert.label = counted
    unrolls = [actor.unroll() for _ in range(args.unrolls)]
    actor.close()
    result = {
        **label_counts(unrolls),  # over the steps the unrolls recorded; the rest over every step played
        "played": len(trace),
        "instruction": sum(kind != "-" for _, kind, _ in trace),
        "plan": sum(skill not in ("-", "done") for _, _, skill in trace),
        "episodes_ended": actor.episodes,
        "seed": args.seed,
    }
    for field in (
        "replay_ends_with_recording",
        "condense_noops",
        "dagger_answer_until_said",
        "dagger_fetch",
    ):
        result[field] = getattr(config, field)
    if args.trace:
        episodes = sorted({e for e, _, _ in trace})
        result["episodes"] = [
            {
                "instruction": [k for k, _ in runs([k for e, k, _ in trace if e == episode and k != "-"])],
                "skills": runs([s for e, _, s in trace if e == episode]),
            }
            for episode in episodes
        ]
    print(json.dumps(result) if args.json else "\n".join(f"{k}: {v}" for k, v in result.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
