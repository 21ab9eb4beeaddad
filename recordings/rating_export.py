"""Rating batches: episodes cut as the paper's annotators saw them, as a self-contained page or for Label Studio.

The page (`export_rating_page`) follows the paper's "sketching" interface (appendix "Human Annotations",
"Annotation Interface"): moving the mouse over a timeline scrubs the rated player's first-person frames,
markers show setter and solver utterances, the prompt is shown only when rating a setter, and the rater
marks "success here" at a frame or "unsuccessful". It is one `index.html` (HTML, CSS, JS and the batch
inline) plus one sprite sheet of frames per episode: no network, works from file:// and from
`playroom rate serve`.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from recordings.protocol import ROLES
from recordings.reader import EpisodeReader

STEP_HZ = 30
"""Recorded episodes step at 30 Hz (the server's and the generator's step rate)."""
# Appendix "Truncation of Frame Sequences for Annotation":
SOLVER_MAX_S = 60.0
"""Solver episodes: at most 60 s from the setter's first utterance (95% of human episodes end by then)."""
SOLVER_AFTER_ANSWER_S = 5.0
"""Solver episodes: nothing more than 5 s after the solver's first utterance (its first answer counts)."""
SETTER_MAX_S = 75.0
"""Setter episodes: at most 75 s (95% of human setters had spoken by then)."""
STUB_MAX_S = 5.0
"""An episode shorter than this in which the setter never spoke is a stub (`is_stub`)."""
BATCH_FORMAT = "playroom-rating-batch"


def rating_window(
    role: str, num_steps: int, setter_say_steps: list[int], solver_say_steps: list[int], hz: int = STEP_HZ
) -> range:
    """Returns the episode steps a rater sees, cut as the paper's appendix says.

    Solver: from the setter's first utterance to 5 s after the solver's first utterance at or after it
    (earlier talk cannot answer the instruction), at most 60 s. Setter: up to and including its first
    utterance, at most 75 s. Where the setter never spoke, a solver window starts at step 0: the paper
    does not say, and an empty window would hide the episode from its rater.
    """
    if role not in ROLES:
        raise ValueError(f"role: expected one of {ROLES}, got {role!r}")
    if role == "setter":
        stop = min(num_steps, round(SETTER_MAX_S * hz))
        if setter_say_steps:
            stop = min(stop, min(setter_say_steps) + 1)
        return range(0, stop)
    first = min(setter_say_steps) if setter_say_steps else 0
    stop = min(num_steps, first + round(SOLVER_MAX_S * hz))
    answers = [s for s in solver_say_steps if s >= first]
    if answers:
        stop = min(stop, min(answers) + round(SOLVER_AFTER_ANSWER_S * hz) + 1)
    return range(first, max(first, stop))


def utterances(episode: EpisodeReader) -> list[dict[str, Any]]:
    """Returns every utterance of an episode as {"step", "speaker", "text"}, in step order."""
    table = episode.table(["step"] + [f"{role}.say" for role in ROLES]).to_pydict()
    said = []
    for i, step in enumerate(table["step"]):
        for role in ROLES:
            if table[f"{role}.say"][i]:
                said.append({"step": int(step), "speaker": role, "text": table[f"{role}.say"][i]})
    return said


def is_stub(episode: EpisodeReader, hz: int = STEP_HZ) -> bool:
    """Returns whether an episode is a stub: no instruction (the setter never spoke) and under `STUB_MAX_S`.

    `/new` in a live session ends the open episode and saves it; one started and replaced at once leaves
    such a stub, which holds nothing to rate.
    """
    said = utterances(episode)
    return _is_stub(len(episode), [u["step"] for u in said if u["speaker"] == "setter"], hz)


def _is_stub(num_steps: int, setter_say_steps: list[int], hz: int) -> bool:
    return not setter_say_steps and num_steps < STUB_MAX_S * hz


@dataclass(frozen=True)
class RatingExportConfig:
    """How a rating batch is cut and laid out."""

    role: str = "solver"
    """Whose performance the raters judge: "solver" or "setter"; their camera is shown."""
    seed: int = 0
    """Shuffles the episode order (raters should not see episodes in recording order)."""
    frame_stride: int = 1
    """Show every n-th step; 1 shows all 30 per second. Success steps stay episode steps either way."""
    sheet_columns: int = 30
    """Frames per row of an episode's sprite sheet (30 = one second per row at stride 1)."""
    fps: int = STEP_HZ
    """Steps per second of the recordings."""
    video_url_prefix: str = ""
    """Label Studio only: prepended to `videos/NNNNNN.mp4` in each task (where the videos will be served)."""
    episode_ids: tuple[int, ...] | None = field(default=None)
    """Only these episode ids of each session; None for all."""
    include_stubs: bool = False
    """Rate stubs too (`is_stub`: no instruction, under `STUB_MAX_S`), which are left out by default."""

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"role: expected one of {ROLES}, got {self.role!r}")
        for name in ("frame_stride", "sheet_columns", "fps"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ValueError(f"{name}: expected an int >= 1, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class _Cut:
    episode: EpisodeReader
    window: range
    said: list[dict[str, Any]]


def _cuts(episodes: list[EpisodeReader], config: RatingExportConfig) -> list[_Cut]:
    """Returns the episodes to rate, in seeded random order, with their windows; skips empty windows and,
    unless `config.include_stubs`, stubs."""
    chosen = [e for e in episodes if config.episode_ids is None or e.start.episode_id in config.episode_ids]
    chosen.sort(key=lambda e: (e.start.session_id, e.start.episode_id))
    cuts = []
    for episode in chosen:
        if config.role not in episode.start.cameras:
            raise ValueError(
                f"episode {episode.start.episode_id} of {episode.start.session_id!r} has no {config.role!r} "
                f"camera (cameras: {episode.start.cameras}); rate the other role or record that camera"
            )
        said = utterances(episode)
        steps = {role: [u["step"] for u in said if u["speaker"] == role] for role in ROLES}
        if not config.include_stubs and _is_stub(len(episode), steps["setter"], config.fps):
            continue
        window = rating_window(config.role, len(episode), steps["setter"], steps["solver"], config.fps)
        if len(window):
            cuts.append(_Cut(episode, window, said))
    order = np.random.default_rng(config.seed).permutation(len(cuts))
    return [cuts[i] for i in order]


_NOTHING_TO_RATE = (
    "episodes: nothing to rate (no episodes, every rating window is empty, or every episode is a stub: "
    f"no instruction and under {STUB_MAX_S:g} s; pass --include-stubs to rate those)"
)


def _batch_id(cuts: list[_Cut], config: RatingExportConfig) -> str:
    keys = [(c.episode.start.session_id, c.episode.start.episode_id) for c in cuts]
    return hashlib.sha256(json.dumps([config.role, config.seed, keys]).encode()).hexdigest()[:12]


def _episode_entry(index: int, cut: _Cut, config: RatingExportConfig) -> dict[str, Any]:
    start = cut.episode.start
    steps = list(cut.window[:: config.frame_stride])
    window = cut.window
    return {
        "index": index,
        "session_id": start.session_id,
        "episode_id": start.episode_id,
        "role": config.role,
        "steps": [steps[0], steps[-1] + 1, config.frame_stride],
        "num_frames": len(steps),
        "num_steps": len(cut.episode),
        "frame_width": start.frame_width,
        "frame_height": start.frame_height,
        # The paper shows the prompt and modifier only for setter sketching (appendix figure "sketching_ui").
        "prompt": start.prompt if config.role == "setter" else None,
        "modifier": start.modifier if config.role == "setter" else None,
        "utterances": [u for u in cut.said if window.start <= u["step"] < window.stop],
    }


def _frames(cut: _Cut, config: RatingExportConfig) -> np.ndarray:
    """Returns uint8 (num_frames, H, W, 3): the rated role's frames of the window."""
    window = cut.window
    return cut.episode.frames(config.role)[window.start : window.stop : config.frame_stride]


def _sheet(frames: np.ndarray, columns: int) -> np.ndarray:
    """Returns frames laid out row-major on a grid `columns` wide: uint8 (rows*H, columns*W, 3)."""
    n, h, w, _ = frames.shape
    columns = min(columns, n)
    rows = -(-n // columns)
    sheet = np.zeros((rows * h, columns * w, 3), np.uint8)
    for i, frame in enumerate(frames):
        r, c = divmod(i, columns)
        sheet[r * h : (r + 1) * h, c * w : (c + 1) * w] = frame
    return sheet


def _write_png(path: Path, rgb: np.ndarray) -> None:
    import cv2

    ok, data = cv2.imencode(".png", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:
        raise RuntimeError(f"{path}: OpenCV could not encode the sprite sheet")
    path.write_bytes(data.tobytes())


def _new_dir(out: str | Path) -> Path:
    out = Path(out)
    if out.exists() and any(out.iterdir()):
        raise FileExistsError(f"{out}: exists and is not empty; pick a new batch directory")
    out.mkdir(parents=True, exist_ok=True)
    return out


def export_rating_page(
    episodes: list[EpisodeReader], out: str | Path, config: RatingExportConfig, source_dir: str = ""
) -> dict[str, Any]:
    """Writes a rating batch (`index.html`, `batch.json`, `frames/*.png`) to `out`; returns the batch.

    `source_dir` is recorded so `playroom import ratings` knows where downloaded ratings belong.
    """
    cuts = _cuts(episodes, config)
    if not cuts:
        raise ValueError(_NOTHING_TO_RATE)
    out = _new_dir(out)
    (out / "frames").mkdir()
    batch: dict[str, Any] = {
        "format": BATCH_FORMAT,
        "format_version": 1,
        "batch_id": _batch_id(cuts, config),
        "role": config.role,
        "seed": config.seed,
        "fps": config.fps,
        "source_dir": source_dir,
        "episodes": [],
    }
    for index, cut in enumerate(cuts):
        entry = _episode_entry(index, cut, config)
        frames = _frames(cut, config)
        entry["sheet"] = f"frames/{index:06d}.png"
        entry["sheet_columns"] = min(config.sheet_columns, len(frames))
        _write_png(out / entry["sheet"], _sheet(frames, config.sheet_columns))
        batch["episodes"].append(entry)
    (out / "batch.json").write_text(json.dumps(batch, indent=1))
    (out / "index.html").write_text(render_page(batch))
    return batch


def render_page(batch: dict[str, Any]) -> str:
    """Returns the rating page for `batch`: HTML with its script and the batch inline."""
    data = resources.files("recordings").joinpath("data")
    template = data.joinpath("rate_page.html").read_text()
    script = data.joinpath("rate_page.js").read_text()
    # "<" escaped so no utterance can close the script element ("</script>" in a chat line).
    batch_json = json.dumps(batch).replace("<", "\\u003c")
    return template.replace("/*BATCH_JSON*/", batch_json).replace("/*SCRIPT*/", script)


LABEL_CONFIG = """<View>
  <Header value="Did the {role} succeed? Mark the moment of success on the timeline."/>
  <Text name="prompt" value="$prompt"/>
  <Text name="chat" value="$chat"/>
  <Video name="video" value="$video" frameRate={fps} timelineHeight="60"/>
  <TimelineLabels name="moment" toName="video">
    <Label value="success here" background="#2ca02c"/>
  </TimelineLabels>
  <Choices name="verdict" toName="video" choice="single" required="true">
    <Choice value="success"/>
    <Choice value="unsuccessful"/>
  </Choices>
</View>
"""


def export_label_studio(
    episodes: list[EpisodeReader], out: str | Path, config: RatingExportConfig
) -> list[dict[str, Any]]:
    """Writes a Label Studio import (`tasks.json`, `label_config.xml`, `videos/*.mp4`); returns the tasks.

    One task per episode: an H.264 mp4 of the rated role's window, the chat, the prompt (setter only), and
    the episode's identity so a Label Studio export can be matched back to the recordings.
    """
    cuts = _cuts(episodes, config)
    if not cuts:
        raise ValueError(_NOTHING_TO_RATE)
    out = _new_dir(out)
    (out / "videos").mkdir()
    tasks = []
    for index, cut in enumerate(cuts):
        entry = _episode_entry(index, cut, config)
        name = f"videos/{index:06d}.mp4"
        fps = config.fps / config.frame_stride
        _write_mp4(out / name, _frames(cut, config), fps)
        chat = "\n".join(
            f"{(u['step'] - cut.window.start) / config.fps:6.2f} s  {u['speaker']}: {u['text']}"
            for u in entry["utterances"]
        )
        data = {key: entry[key] for key in ("session_id", "episode_id", "role", "num_frames")}
        prompt = f"{entry['prompt']} ({entry['modifier']})" if config.role == "setter" else ""
        data |= {
            "video": config.video_url_prefix + name,
            "prompt": prompt,
            "chat": chat,
            "first_step": cut.window.start,
            "frame_stride": config.frame_stride,
            "fps": fps,
        }
        tasks.append({"data": data})
    (out / "tasks.json").write_text(json.dumps(tasks, indent=1))
    fps_attr = quoteattr(f"{config.fps / config.frame_stride:.1f}")
    (out / "label_config.xml").write_text(LABEL_CONFIG.format(role=config.role, fps=fps_attr))
    return tasks


def _write_mp4(path: Path, frames: np.ndarray, fps: float) -> None:
    """Writes frames as H.264 yuv420p without B-frames (Label Studio counts frames from the browser)."""
    from fractions import Fraction

    import av

    rate = Fraction(fps).limit_denominator(1000)
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=rate, options={"crf": "18", "bf": "0"})
        stream.width, stream.height = frames.shape[2], frames.shape[1]
        stream.pix_fmt = "yuv420p"
        stream.time_base = 1 / rate
        for i, frame in enumerate(frames):
            video_frame = av.VideoFrame.from_ndarray(frame, format="rgb24")
            video_frame.pts = i
            for packet in stream.encode(video_frame):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
