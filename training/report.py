"""`playroom eval report`: every evaluation in one Markdown (and HTML) report with PNG charts.

Sections, each present when its input is given:
- probe tasks: `playroom eval probes --json` outputs with Wilson 95% intervals, beside the paper's rows
  (section "Scripted Probe Tasks", package data `sim.catalogue.paper_probe_scores`);
- interactive evaluation: success by prompt category with 95% intervals from recorded sessions
  (`training.session_eval`);
- setter metrics beside the paper's table (`training.setter_metrics`);
- the evaluation model: balanced accuracy, calibration (reliability bins) and predicted against measured
  success rates across agents, beside the paper's 82.17% and R² 0.923 (section "Evaluation Models").
`write_report` returns the numbers (what `--json` prints), including `eval_model_balanced_accuracy` and
`eval_model_r2_across_agents`.
"""

from __future__ import annotations

import html
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

PAPER_EVAL_MODEL = {
    "balanced_accuracy_human": 0.8217,
    "balanced_accuracy_bgra": 0.6247,
    "r2_across_agents": 0.923,
}
"""Paper, section "Evaluation Models": balanced accuracy on human data and on BGR·A rollouts, and R²."""


@dataclass(frozen=True)
class ReportInputs:
    """What goes into the report."""

    out: str
    """Directory for report.md, report.html and the PNG charts."""
    probes: tuple[str, ...] = ()
    """Files holding `playroom eval probes --json` output (one solver each)."""
    sessions: str | None = None
    """Recorded sessions of interactive evaluation."""
    setter: str | None = None
    """Recorded sessions for the setter metrics (None: `sessions`)."""
    eval_model: str | None = None
    """The evaluation model (`training.evaluation.bundled.resolve`: auto, default, none or a model directory
    from `playroom eval model train`; None: none). It is reported, and judges the session episodes nothing
    else judged."""
    eval_data: tuple[str, ...] | None = None
    """Held-out examples to score the model on (None: the model directory's held_out_score.json)."""
    html: bool = True
    """Also write report.html (the same content, images inline by reference)."""


def _cell(row: dict | None) -> str:
    if row is None:
        return "-"
    return f"{row['success']:.2f} [{row['ci95_low']:.2f}, {row['ci95_high']:.2f}]"


def _clean(value):
    """Returns `value` with NaN as None (strict JSON)."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    return value


def _fmt(value, digits: int = 3) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def load_probe_results(paths) -> list[dict]:
    """Returns the probe results of `playroom eval probes --json` files; ValueError names a bad file."""
    from training.probe_eval import PROBE_KINDS

    out = []
    for p in map(Path, paths):
        try:
            value = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"--probes {p}: not a readable JSON file ({exc})") from exc
        tasks = {k: v for k, v in value.items() if k in PROBE_KINDS}
        if not tasks or not all(isinstance(v, dict) and "success" in v for v in tasks.values()):
            raise ValueError(
                f"--probes {p}: expected `playroom eval probes --json` output (task -> success, CI)"
            )
        out.append({"solver": str(value.get("solver", p.stem)), "tasks": tasks, "file": str(p)})
    return out


def _probe_section(results: list[dict], out: Path, lines: list[str], files: dict) -> None:
    from sim.catalogue import paper_probe_scores
    from training.charts import bar_chart
    from training.probe_eval import PROBE_KINDS

    paper = paper_probe_scores()
    lines += [
        "## Scripted probe tasks",
        "",
        "Success with 95% Wilson intervals; the paper's rows below ours.",
        "",
    ]
    lines += ["| agent | " + " | ".join(PROBE_KINDS) + " |", "|---|" + "---|" * len(PROBE_KINDS)]
    for r in results:
        lines.append(
            f"| **{r['solver']} (ours)** | "
            + " | ".join(_cell(r["tasks"].get(k)) for k in PROBE_KINDS)
            + " |"
        )
    for row, scores in paper.items():
        lines.append(f"| {row} (paper) | " + " | ".join(f"{scores[k]:.2f}" for k in PROBE_KINDS) + " |")
    series = {
        r["solver"]: [
            (t["success"], t["ci95_low"], t["ci95_high"]) if (t := r["tasks"].get(k)) else None
            for k in PROBE_KINDS
        ]
        for r in results
    }
    refs = {f"{row} (paper)": [scores[k] for k in PROBE_KINDS] for row, scores in list(paper.items())[:3]}
    files["probes_png"] = bar_chart(
        out / "probes.png", "Scripted probe tasks (95% CI)", PROBE_KINDS, series, refs
    )
    lines += ["", "![probe tasks](probes.png)", ""]


def _sessions_section(result: dict, out: Path, lines: list[str], files: dict) -> None:
    from training.charts import bar_chart

    lines += ["## Interactive evaluation", ""]
    model = result.get("eval_model")
    judged = ", ".join(f"{k} {v}" for k, v in result.get("judged_by", {}).items() if v) or "none"
    lines += [
        "Success by prompt category with 95% Wilson intervals; each episode judged by its raters' majority, "
        "else the live setter's verdict, else the task check"
        + (
            f", else the evaluation model ({model['dir']}, threshold {model['threshold']:.3f})"
            if model
            else ""
        )
        + f". Judged by: {judged}. Unjudged episodes: {result['unjudged_episodes']}. Episode types: "
        + (", ".join(f"{k} {v}" for k, v in sorted(result["episode_types"].items())) or "none"),
        "",
        "| solver | prompt | success [95% CI] | episodes | of them judged by the evaluation model |",
        "|---|---|---|---|---|",
    ]
    for solver, cells in sorted(result["solvers"].items()):
        for category, row in cells.items():
            lines.append(
                f"| {solver} | {category} | {_cell(row)} | {row['episodes']} | {row.get('by_model', 0)} |"
            )
    categories = sorted({c for cells in result["solvers"].values() for c in cells})
    if categories:
        series = {
            solver: [
                (r["success"], r["ci95_low"], r["ci95_high"]) if (r := cells.get(c)) else None
                for c in categories
            ]
            for solver, cells in sorted(result["solvers"].items())
        }
        files["sessions_png"] = bar_chart(
            out / "sessions.png", "Interactive evaluation by prompt (95% CI)", categories, series
        )
        lines += ["", "![interactive evaluation](sessions.png)"]
    lines.append("")


def _setter_section(metrics: dict, lines: list[str]) -> None:
    from training.setter_metrics import METRICS, PAPER_SETTER_METRICS

    lines += [
        "## Setter metrics",
        "",
        "| setter | " + " | ".join(METRICS) + " | episodes |",
        "|---|" + "---|" * 5,
    ]
    lines.append(
        "| **ours** | " + " | ".join(_fmt(metrics[k]) for k in METRICS) + f" | {int(metrics['episodes'])} |"
    )
    for row, values in PAPER_SETTER_METRICS.items():
        lines.append(f"| {row} (paper) | " + " | ".join(_fmt(values[k]) for k in METRICS) + " | - |")
    lines.append("")


def _eval_model_section(result: dict, out: Path, lines: list[str], files: dict) -> None:
    from training.charts import reliability_chart, scatter_chart

    lines += [
        "## Evaluation model",
        "",
        f"Held-out episodes: {result['episodes']} ({result['successes']} successful); threshold "
        f"{result['threshold']:.3f} chosen on the validation split.",
        "",
        "| measure | ours | paper |",
        "|---|---|---|",
        f"| balanced accuracy | {_fmt(result['balanced_accuracy'])} | "
        f"{PAPER_EVAL_MODEL['balanced_accuracy_human']:.4f} (human data), "
        f"{PAPER_EVAL_MODEL['balanced_accuracy_bgra']:.4f} (BGR·A) |",
        f"| R² across agents (trend line) | {_fmt(result['r2_across_agents'])} | {PAPER_EVAL_MODEL['r2_across_agents']} |",
        f"| R² about y = x | {_fmt(result['r2_identity_across_agents'])} | - |",
        f"| trend slope | {_fmt(result['trend_slope'])} | close to 1 |",
        f"| accuracy | {_fmt(result['accuracy'])} | - |",
        f"| model-selection score (our analogue: 0.5 scripted players, 0.25 near-random, 0.25 trained agents) | "
        f"{_fmt((result.get('selection_score') or {}).get('score'))} | - |",
        f"| expected calibration error | {_fmt(result['expected_calibration_error'])} | - |",
        "",
        "| agent | episodes | measured success | predicted success | balanced accuracy |",
        "|---|---|---|---|---|",
    ]
    for agent, row in result["per_agent"].items():
        lines.append(
            f"| {agent} | {row['episodes']} | {row['measured_success']:.3f} | {row['predicted_success']:.3f} | "
            f"{_fmt(row['balanced_accuracy'])} |"
        )
    lines += [
        "",
        "Calibration (reliability bins):",
        "",
        "| bin | episodes | mean predicted | observed |",
        "|---|---|---|---|",
    ]
    for b in result["reliability_bins"]:
        lines.append(
            f"| {b['low']:.1f}-{b['high']:.1f} | {b['count']} | {_fmt(b['mean_predicted'])} | {_fmt(b['observed'])} |"
        )
    files["calibration_png"] = reliability_chart(
        out / "calibration.png", "Evaluation model calibration", result["reliability_bins"]
    )
    points = {a: (r["measured_success"], r["predicted_success"]) for a, r in result["per_agent"].items()}
    files["agents_png"] = scatter_chart(
        out / "agents.png", "Predicted vs measured success across agents", points
    )
    lines += ["", "![calibration](calibration.png)", "", "![agents](agents.png)", ""]


def _eval_model_result(inputs: ReportInputs, directory: Path | None) -> dict | None:
    from training.evaluation.data import load_examples
    from training.evaluation.trainer import score

    if directory is None:
        return None
    if inputs.eval_data:
        result = score(directory, load_examples(inputs.eval_data)) | {"data": list(inputs.eval_data)}
    else:
        path = directory / "held_out_score.json"
        if not path.exists():
            raise ValueError(
                f"--eval-model {inputs.eval_model}: no held_out_score.json in {directory}; pass --eval-data with "
                "held-out examples"
            )
        result = json.loads(path.read_text())
    result.pop("probability", None)
    return result | {"dir": str(directory)}


def to_html(markdown: str, title: str) -> str:
    """Returns a standalone HTML page of the report's Markdown subset (headings, tables, images, text)."""
    body, table = [], []

    def inline(text: str) -> str:
        text = html.escape(text)
        return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)

    def flush() -> None:
        if table:
            rows = [r for r in table if not re.fullmatch(r"\|(-+\|)+", r.replace(" ", ""))]
            cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows]
            head = "".join(f"<th>{inline(c)}</th>" for c in cells[0])
            rest = "".join("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>" for r in cells[1:])
            body.append(f"<table><tr>{head}</tr>{rest}</table>")
            table.clear()

    for line in markdown.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if m := re.fullmatch(r"(#+) (.*)", line):
            n = len(m.group(1))
            body.append(f"<h{n}>{inline(m.group(2))}</h{n}>")
        elif m := re.fullmatch(r"!\[(.*)\]\((.*)\)", line):
            body.append(f'<p><img alt="{html.escape(m.group(1))}" src="{html.escape(m.group(2))}"></p>')
        elif line.strip():
            body.append(f"<p>{inline(line)}</p>")
    flush()
    style = (
        "body{font-family:sans-serif;max-width:960px;margin:2em auto}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}"
    )
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n"
    )


def write_report(inputs: ReportInputs) -> dict:
    """Writes the report and its charts; returns the numbers in it (strict-JSON-ready)."""
    from training.evaluation.bundled import resolve
    from training.session_eval import evaluate_sessions
    from training.setter_metrics import setter_metrics_of_dir

    model_dir = resolve(inputs.eval_model)
    out = Path(inputs.out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# Playroom evaluation report", ""]
    files: dict[str, str] = {}
    numbers: dict = {}
    probes = load_probe_results(inputs.probes)
    if probes:
        _probe_section(probes, out, lines, files)
        numbers["probes"] = {r["solver"]: r["tasks"] for r in probes}
    if inputs.sessions:
        numbers["sessions"] = evaluate_sessions(inputs.sessions, model_dir)
        _sessions_section(numbers["sessions"], out, lines, files)
    setter_dir = inputs.setter or inputs.sessions
    if setter_dir:
        if not Path(setter_dir).is_dir():
            raise ValueError(f"--setter {setter_dir}: not a directory of recorded sessions")
        numbers["setter_metrics"] = setter_metrics_of_dir(setter_dir)
        _setter_section(numbers["setter_metrics"], lines)
    result = _eval_model_result(inputs, model_dir)
    if result is not None:
        _eval_model_section(result, out, lines, files)
        numbers["eval_model"] = result
        numbers["eval_model_balanced_accuracy"] = result["balanced_accuracy"]
        numbers["eval_model_r2_across_agents"] = result["r2_across_agents"]
    if len(lines) == 2:
        lines.append("Nothing to report: pass --probes, --sessions, --setter or --eval-model.")
    markdown = "\n".join(lines) + "\n"
    (out / "report.md").write_text(markdown)
    files["markdown"] = str(out / "report.md")
    if inputs.html:
        (out / "report.html").write_text(to_html(markdown, "Playroom evaluation report"))
        files["html"] = str(out / "report.html")
    numbers["files"] = files
    return _clean(numbers)
