"""PNG charts for the evaluation report, drawn with OpenCV (a dependency already; matplotlib is not).

Three kinds: grouped bars with 95% interval whiskers and optional reference markers (probe tasks beside
the paper's rows, sessions by prompt), a reliability diagram (calibration), and a scatter of predicted
against measured success rates with the identity line (agents). Every function writes one PNG and returns
its path; values are rates in [0, 1].
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 900, 420
MARGIN_LEFT, MARGIN_RIGHT, MARGIN_TOP, MARGIN_BOTTOM = 60, 20, 40, 90
PALETTE = (
    (214, 120, 31), (44, 160, 44), (40, 39, 214), (189, 103, 148), (75, 86, 140), (194, 119, 227),
    (127, 127, 127), (34, 189, 188), (207, 190, 23),
)  # fmt: skip
"""BGR colours of the series, in order."""
FONT = 0  # cv2.FONT_HERSHEY_SIMPLEX
LABEL_SCALE = 0.38
"""Font scale of axis labels and legends."""
MAX_LABEL_CHARS = 32
"""Longer group labels are cut (every prompt name is shorter)."""


def _canvas(title: str, height: int = HEIGHT):
    import cv2

    image = np.full((height, WIDTH, 3), 255, np.uint8)
    cv2.putText(image, title, (MARGIN_LEFT, 26), FONT, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    return image


def _axes(image, y_label: str = "success", bottom: int = MARGIN_BOTTOM) -> tuple[int, int, int, int]:
    import cv2

    x0, x1 = MARGIN_LEFT, WIDTH - MARGIN_RIGHT
    y0, y1 = image.shape[0] - bottom, MARGIN_TOP
    for v in np.linspace(0, 1, 6):
        y = int(round(y0 + (y1 - y0) * v))
        cv2.line(image, (x0, y), (x1, y), (225, 225, 225), 1)
        cv2.putText(image, f"{v:.1f}", (8, y + 4), FONT, 0.4, (80, 80, 80), 1, cv2.LINE_AA)
    cv2.line(image, (x0, y0), (x1, y0), (0, 0, 0), 1)
    cv2.line(image, (x0, y0), (x0, y1), (0, 0, 0), 1)
    cv2.putText(image, y_label, (8, MARGIN_TOP - 8), FONT, 0.4, (80, 80, 80), 1, cv2.LINE_AA)
    return x0, x1, y0, y1


def _write(image, path: str | Path) -> str:
    import cv2

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), image):
        raise ValueError(f"chart: could not write {path}")
    return str(path)


def _legend(image, names: Sequence[str], x: int, y: int, markers: Sequence[str] = ()) -> None:
    import cv2

    for i, name in enumerate(names):
        colour = PALETTE[i % len(PALETTE)]
        cv2.rectangle(image, (x, y + 14 * i - 8), (x + 10, y + 14 * i + 2), colour, -1)
        cv2.putText(image, name[:28], (x + 14, y + 14 * i + 2), FONT, 0.38, (0, 0, 0), 1, cv2.LINE_AA)
    for j, name in enumerate(markers):
        yy = y + 14 * (len(names) + j)
        cv2.drawMarker(image, (x + 5, yy - 3), (0, 0, 0), [1, 3, 4, 2][j % 4], 9, 1)
        cv2.putText(image, name[:28], (x + 14, yy + 2), FONT, 0.38, (0, 0, 0), 1, cv2.LINE_AA)


def bar_chart(
    path: str | Path,
    title: str,
    groups: Sequence[str],
    series: dict[str, Sequence[tuple[float, float, float] | None]],
    references: dict[str, Sequence[float | None]] | None = None,
) -> str:
    """Writes grouped bars: `series[name][g]` = (rate, ci low, ci high) or None; `references` as markers.

    Every group is labelled in full (`group_labels`): side by side in two staggered rows where they fit,
    else upright under their bars on a canvas made taller for them.
    """
    import cv2

    legend_w = 190
    plot_x1 = WIDTH - MARGIN_RIGHT - legend_w
    group_w = (plot_x1 - MARGIN_LEFT) / max(1, len(groups))
    labels, upright = group_labels(groups, group_w)
    bottom = MARGIN_BOTTOM
    if upright:
        bottom = max(MARGIN_BOTTOM, 16 + max(_text_size(label)[0] for label in labels))
    image = _canvas(title, HEIGHT + bottom - MARGIN_BOTTOM)
    x0, x1, y0, y1 = _axes(image, bottom=bottom)
    names = list(series)
    bar_w = group_w * 0.8 / max(1, len(names))

    def y_of(v: float) -> int:
        return int(round(y0 + (y1 - y0) * float(np.clip(v, 0, 1))))

    for g, label in enumerate(labels):
        gx = x0 + g * group_w + group_w * 0.1
        for s, name in enumerate(names):
            value = series[name][g]
            if value is None:
                continue
            rate, low, high = value
            left, right = int(gx + s * bar_w), int(gx + (s + 1) * bar_w) - 2
            cv2.rectangle(image, (left, y_of(rate)), (right, y0), PALETTE[s % len(PALETTE)], -1)
            mid = (left + right) // 2
            cv2.line(image, (mid, y_of(low)), (mid, y_of(high)), (0, 0, 0), 1)
            for yv in (low, high):
                cv2.line(image, (mid - 3, y_of(yv)), (mid + 3, y_of(yv)), (0, 0, 0), 1)
        for r, values in enumerate((references or {}).values()):
            if values[g] is not None:
                cx = int(gx + group_w * 0.8 * (r + 1) / (len(references) + 1))
                cv2.drawMarker(image, (cx, y_of(values[g])), (0, 0, 0), [1, 3, 4, 2][r % 4], 9, 1)
        if upright:
            _upright_text(image, label, int(x0 + (g + 0.5) * group_w), y0 + 6)
        else:
            origin = (int(gx), y0 + 16 + 12 * (g % 2))  # alternate rows, so each label has two groups' width
            cv2.putText(image, label, origin, FONT, LABEL_SCALE, (0, 0, 0), 1, cv2.LINE_AA)
    _legend(image, names, plot_x1 + 14, MARGIN_TOP + 10, list(references or {}))
    return _write(image, path)


def group_labels(groups: Sequence[str], group_w: float) -> tuple[list[str], bool]:
    """Returns one distinct label per group and whether they must stand upright to fit `group_w` pixels.

    Side by side, alternate labels share a row, so each may take two groups' width. Labels are the groups'
    names, cut at `MAX_LABEL_CHARS` (a cut that makes two alike gets its group's number appended).
    """
    labels = [g if len(g) <= MAX_LABEL_CHARS else g[: MAX_LABEL_CHARS - 1] + "~" for g in groups]
    for i, label in enumerate(labels):
        if labels.count(label) > 1:
            labels[i] = f"{label[: MAX_LABEL_CHARS - 4]} #{i + 1}"
    upright = any(_text_size(label)[0] > 2 * group_w - 6 for label in labels)
    return labels, upright


def _text_size(text: str) -> tuple[int, int]:
    """Returns (width, height) in pixels of `text` at `LABEL_SCALE`, descenders included."""
    import cv2

    (w, h), baseline = cv2.getTextSize(text, FONT, LABEL_SCALE, 1)
    return w, h + baseline


def _upright_text(image, text: str, cx: int, top: int) -> None:
    """Draws `text` reading upwards, centred on column `cx`, its end at row `top` (under an axis)."""
    import cv2

    (w, h), baseline = cv2.getTextSize(text, FONT, LABEL_SCALE, 1)
    patch = np.full((h + baseline + 4, w + 4, 3), 255, np.uint8)
    cv2.putText(patch, text, (2, 2 + h), FONT, LABEL_SCALE, (0, 0, 0), 1, cv2.LINE_AA)
    patch = cv2.rotate(patch, cv2.ROTATE_90_COUNTERCLOCKWISE)  # (w + 4, h + baseline + 4, 3)
    left = max(0, cx - patch.shape[1] // 2)
    region = image[top : top + patch.shape[0], left : left + patch.shape[1]]
    np.minimum(region, patch[: region.shape[0], : region.shape[1]], out=region)


def reliability_chart(path: str | Path, title: str, bins: Sequence[dict]) -> str:
    """Writes a reliability diagram: observed success rate per predicted-probability bin, and the diagonal."""
    import cv2

    image = _canvas(title)
    x0, x1, y0, y1 = _axes(image, "observed")
    x1 = x0 + (y0 - y1)  # square plot

    def point(p: float, o: float) -> tuple[int, int]:
        return int(round(x0 + (x1 - x0) * p)), int(round(y0 + (y1 - y0) * o))

    cv2.line(image, point(0, 0), point(1, 1), (160, 160, 160), 1, cv2.LINE_AA)
    total = max(1, sum(b["count"] for b in bins))
    for b in bins:
        if not b["count"]:
            continue
        left, _ = point(b["low"], 0)
        right, _ = point(b["high"], 0)
        _, top = point(0, b["observed"])
        cv2.rectangle(image, (left + 1, top), (right - 1, y0), PALETTE[0], -1)
        cv2.circle(image, point(b["mean_predicted"], b["observed"]), 3, (0, 0, 0), -1)
        share = b["count"] / total
        cv2.putText(image, f"{share:.0%}", (left + 2, y0 + 14), FONT, 0.33, (0, 0, 0), 1, cv2.LINE_AA)
    for v in np.linspace(0, 1, 6):
        cv2.putText(
            image, f"{v:.1f}", (point(v, 0)[0] - 8, y0 + 30), FONT, 0.35, (80, 80, 80), 1, cv2.LINE_AA
        )
    cv2.putText(
        image,
        "predicted probability (share of episodes under each bin)",
        (x0, y0 + 48),
        FONT,
        0.4,
        (0, 0, 0),
        1,
    )
    return _write(image, path)


def scatter_chart(path: str | Path, title: str, points: dict[str, tuple[float, float]]) -> str:
    """Writes predicted (y) against measured (x) success rates per agent, with the identity line."""
    import cv2

    image = _canvas(title)
    x0, x1, y0, y1 = _axes(image, "predicted")
    x1 = x0 + (y0 - y1)

    def point(m: float, p: float) -> tuple[int, int]:
        return int(round(x0 + (x1 - x0) * m)), int(round(y0 + (y1 - y0) * p))

    cv2.line(image, point(0, 0), point(1, 1), (160, 160, 160), 1, cv2.LINE_AA)
    for i, (measured, predicted) in enumerate(points.values()):
        colour = PALETTE[i % len(PALETTE)]
        cv2.circle(image, point(measured, predicted), 5, colour, -1)
    _legend(image, list(points), x1 + 30, MARGIN_TOP + 10)
    for v in np.linspace(0, 1, 6):
        cv2.putText(
            image, f"{v:.1f}", (point(v, 0)[0] - 8, y0 + 16), FONT, 0.35, (80, 80, 80), 1, cv2.LINE_AA
        )
    cv2.putText(image, "measured success rate (task checks)", (x0, y0 + 36), FONT, 0.4, (0, 0, 0), 1)
    return _write(image, path)


def scaling_chart(
    path: str | Path,
    title: str,
    points: Sequence[tuple[float, float, float, float]],
    references: dict[str, tuple[float, float]] | None = None,
    x_label: str = "demonstration episodes (log scale)",
) -> str:
    """Writes rate against amount on a log axis: `points` (amount, rate, ci low, ci high) joined by a line
    with interval whiskers; `references` name -> (amount, rate) as black markers (e.g. the paper's)."""
    import cv2

    image = _canvas(title)
    x0, x1, y0, y1 = _axes(image, "pooled success")
    legend_w = 190
    plot_x1 = x1 - legend_w
    amounts = [p[0] for p in points] + [r[0] for r in (references or {}).values()]
    low_exp = np.floor(np.log10(max(1.0, min(amounts) / 1.5)))
    high_exp = np.ceil(np.log10(max(amounts) * 1.5))

    def x_of(amount: float) -> int:
        share = (np.log10(max(amount, 1.0)) - low_exp) / max(1e-9, high_exp - low_exp)
        return int(round(x0 + 10 + (plot_x1 - x0 - 20) * share))

    def y_of(v: float) -> int:
        return int(round(y0 + (y1 - y0) * float(np.clip(v, 0, 1))))

    for e in range(int(low_exp), int(high_exp) + 1):
        x = x_of(10.0**e)
        cv2.line(image, (x, y0), (x, y0 + 4), (0, 0, 0), 1)
        cv2.putText(image, f"1e{e}", (x - 10, y0 + 18), FONT, 0.38, (80, 80, 80), 1, cv2.LINE_AA)
    cv2.putText(image, x_label, (x0, y0 + 40), FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    ordered = sorted(points)
    colour = PALETTE[0]
    for (a, r, _, _), (b, s, _, _) in zip(ordered, ordered[1:], strict=False):
        cv2.line(image, (x_of(a), y_of(r)), (x_of(b), y_of(s)), colour, 2, cv2.LINE_AA)
    for amount, rate, low, high in ordered:
        x = x_of(amount)
        cv2.line(image, (x, y_of(low)), (x, y_of(high)), (0, 0, 0), 1)
        for yv in (low, high):
            cv2.line(image, (x - 3, y_of(yv)), (x + 3, y_of(yv)), (0, 0, 0), 1)
        cv2.circle(image, (x, y_of(rate)), 4, colour, -1)
    for r, (amount, rate) in enumerate((references or {}).values()):
        cv2.drawMarker(image, (x_of(amount), y_of(rate)), (0, 0, 0), [1, 3, 4, 2][r % 4], 11, 2)
    _legend(image, ["ours (95% interval)"], plot_x1 + 14, MARGIN_TOP + 10, list(references or {}))
    return _write(image, path)
