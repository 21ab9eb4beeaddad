"""`playroom eval sessions DIR`: interactive-evaluation success by prompt category, with 95% intervals.

The paper's interactive human evaluation (section "Interactive Human Evaluation") reports, per agent, the
share of live episodes that human raters, annotating the solver side offline, judged successful, for
instruction-following and question-answering tasks; grouping by prompt category is ours (the paper breaks
its observational evaluation down by prompt). Here every recorded episode counts once, judged by (in
order) its solver ratings' majority, the live setter's verdict, the task check, or (given one) the evaluation
model; episodes nothing judged are counted as unjudged. Episodes are grouped by the solver that played and by the prompt
category of `sim.prompts.PROMPTS` (the header's prompt is its name or the full text shown to the setter).
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path


def prompt_category(prompt: str, instruction: str = "") -> str:
    """Returns the `sim.prompts.PROMPTS` name of a header's prompt ("other" if it is none of them).

    Without a prompt (a person set their own task), the kind of the setter's first instruction decides
    ("lift the red duck" -> lift) when `sim.phrasing` can read it.
    """
    from sim.phrasing import parse
    from sim.prompts import PROMPT_KINDS, PROMPTS

    if prompt in PROMPTS:
        return prompt
    for name, text in PROMPTS.items():
        if prompt and prompt.startswith(text.rstrip(".")):
            return name
    parsed = parse(instruction) if instruction and not prompt else None
    if parsed is not None:
        by_kind = {kind: name for name, kind in PROMPT_KINDS.items() if kind}
        return by_kind.get(parsed.kind, "other")
    return "other"


def first_setter_utterance(episode) -> str:
    """Returns the setter's first utterance of a recorded episode ("" if it said nothing)."""
    return next((s for s in episode.table(["setter.say"]).column("setter.say").to_pylist() if s), "")


def solver_name(start) -> str:
    """Returns "kind:name" of the solver of an episode header."""
    info = start.roles["solver"]
    return f"{info.kind}:{info.name}" if info.name else info.kind


def evaluate_sessions(root: str | Path, eval_model: str | Path | None = None) -> dict:
    """Returns success rates with Wilson 95% intervals per solver and prompt category, and overall.

    With `eval_model` (a model directory, `training.evaluation.bundled.resolve`), episodes that nothing else
    judged get the model's verdict; each cell says how many of its episodes it judged (`by_model`), and
    `judged_by` counts the episodes of each judge.
    """
    from recordings.reader import iter_sessions
    from training.annotation import episode_type
    from training.evaluation.data import JUDGES, recorded_judgement, recording_example
    from training.probe_eval import wilson_interval

    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"sessions: {root} is not a directory of recorded sessions")
    judge = None
    if eval_model is not None:
        from training.evaluation.bundled import Judge

        judge = Judge(eval_model)
    # solver -> category -> [wins, episodes, judged by the model]
    counts: dict[str, dict[str, list[int]]] = defaultdict(lambda: defaultdict(lambda: [0, 0, 0]))
    unjudged, problems, types = 0, [], defaultdict(int)
    judged_by = dict.fromkeys(JUDGES, 0)

    def count(solver: str, category: str, label: bool, by_model: bool) -> None:
        cell = counts[solver]
        for key in (category, "all"):
            cell[key][0] += int(label)
            cell[key][1] += 1
            cell[key][2] += int(by_model)

    for session in iter_sessions(root):
        pending = []  # (solver, category, example) of the episodes left to the model
        for episode in session:
            label, _, by = recorded_judgement(episode)
            types[episode_type(episode.start)] += 1
            solver = solver_name(episode.start)
            category = prompt_category(episode.start.prompt, first_setter_utterance(episode))
            if label is None and judge is not None:
                row = recording_example(episode, False, None, judge.num_frames)
                if row is not None:
                    pending.append((solver, category, row))
                    continue
            if label is None:
                unjudged += 1
                continue
            judged_by[by] += 1
            count(solver, category, bool(label), False)
        if pending:
            probability = judge.probabilities([row for _, _, row in pending])
            for (solver, category, _), p in zip(pending, probability, strict=True):
                judged_by["evaluation model"] += 1
                count(solver, category, bool(p >= judge.threshold), True)
        problems += [str(p) for p in session.problems]

    def row(wins: int, n: int, by_model: int) -> dict:
        low, high = wilson_interval(wins, n)
        return {
            "success": round(wins / n, 4),
            "ci95_low": round(low, 4),
            "ci95_high": round(high, 4),
            "episodes": n,
            "by_model": by_model,
        }

    solvers = {
        solver: {category: row(*wn) for category, wn in sorted(cells.items())}
        for solver, cells in counts.items()
    }
    return {
        "solvers": solvers,
        "unjudged_episodes": unjudged,
        "judged_by": judged_by,
        "eval_model": judge.describe() if judge is not None else None,
        "episode_types": dict(types),
        "problems": problems,
    }


def markdown_table(result: dict) -> str:
    """Returns the per-solver, per-category success rates as a Markdown table."""
    lines = [
        "| solver | prompt | success [95% CI] | episodes | judged by the evaluation model |",
        "|---|---|---|---|---|",
    ]
    for solver, cells in sorted(result["solvers"].items()):
        for category, r in cells.items():
            lines.append(
                f"| {solver} | {category} | {r['success']:.2f} [{r['ci95_low']:.2f}, {r['ci95_high']:.2f}] | "
                f"{r['episodes']} | {r.get('by_model', 0)} |"
            )
    model = result.get("eval_model")
    if model:
        held = model.get("held_out_balanced_accuracy")
        lines.append(
            f"\nEvaluation model: {model['dir']} (threshold {model['threshold']:.3f}"
            + (f"; balanced accuracy {held:.3f} on its held-out episodes" if held is not None else "")
            + ")."
        )
    if result.get("unjudged_episodes"):
        lines.append(f"\n{result['unjudged_episodes']} episodes nothing judged are left out.")
    return "\n".join(lines) + "\n"
