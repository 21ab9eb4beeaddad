"""`playroom export rrd`: an episode as a Rerun recording (both views, chat, actions, task-check timeline)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from recordings.protocol import MOVES, ROLES, to_json_dict
from recordings.reader import EpisodeReader
from recordings.schema import fixed_column

AVATAR_RGBA = {"setter": (51, 107, 242, 255), "solver": (255, 128, 26, 255)}
"""The avatars' points on the map: the blue setter and the orange solver of the room (`sim.mjcf.AVATAR_RGB`,
docs/sim.md), so a dot has its avatar's colour in the views."""


def export_rrd(episode: EpisodeReader, path: str | Path) -> None:
    """Writes `episode` to a .rrd file that the stock Rerun viewer (0.41) opens."""
    import rerun as rr  # only here: recordings must import without rerun

    start, end = episode.start, episode.end
    recording = rr.RecordingStream(
        "playroom", recording_id=f"{start.session_id}-episode-{start.episode_id:06d}", send_properties=True
    )
    recording.save(str(path))
    table = episode.table()
    steps = table.column("step").to_numpy()
    sim_time = table.column("sim_time_s").to_numpy()
    times = [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("sim_time", duration=sim_time)]

    header = "\n".join(
        [
            f"# Episode {start.episode_id} of session `{start.session_id}`",
            f"- prompt: {_prompt_line(start.prompt, start.modifier)}",
            f"- room seed: {start.room_seed}",
            *(
                f"- {role}: {info.kind} {info.name} {info.checkpoint_sha256 or ''}"
                for role, info in start.roles.items()
            ),
            f"- end: {end.reason}, verdict {end.verdict}, success step {end.success_step}, task check {end.task_success}",
            f"- ratings: {[to_json_dict(r) for r in episode.ratings]}",
        ]
    )
    recording.log("episode", rr.TextDocument(header, media_type=rr.MediaType.MARKDOWN), static=True)

    for role in ROLES:
        recording.send_columns(
            f"actions/{role}/move",
            times,
            rr.Scalars.columns(scalars=table.column(f"{role}.move").to_numpy().astype(np.float64)),
        )
        look = fixed_column(table, f"{role}.look", "<f4").astype(np.float64)
        for axis, name in enumerate(("look_yaw", "look_pitch")):
            recording.send_columns(f"actions/{role}/{name}", times, rr.Scalars.columns(scalars=look[:, axis]))
        grab = table.column(f"{role}.grab").to_numpy(zero_copy_only=False).astype(np.float64)
        recording.send_columns(f"actions/{role}/grab", times, rr.Scalars.columns(scalars=grab))
        held = table.column(f"{role}.held").to_numpy().astype(np.float64)
        recording.send_columns(f"state/{role}/held", times, rr.Scalars.columns(scalars=held))
    positions = {role: fixed_column(table, f"{role}.pos_m", "<f4") for role in ROLES}
    says = {role: table.column(f"{role}.say").to_pylist() for role in ROLES}
    moves = {role: table.column(f"{role}.move").to_pylist() for role in ROLES}
    checks = table.column("task_check").to_pylist()

    frames = {camera: episode.frames(camera) for camera in start.cameras}  # (N, H, W, 3) each
    previous_check = None
    for i, step in enumerate(steps):
        recording.set_time("step", sequence=int(step))
        recording.set_time("sim_time", duration=float(sim_time[i]))
        for camera in start.cameras:
            recording.log(f"views/{camera}", rr.Image(frames[camera][i]))
        recording.log(
            "world/avatars",
            rr.Points3D(
                np.stack([positions[r][i] for r in ROLES]),
                labels=[f"{r}: {MOVES[moves[r][i]]}" for r in ROLES],
                colors=[AVATAR_RGBA[r] for r in ROLES],
                radii=0.15,
            ),
        )
        for role in ROLES:
            if says[role][i]:
                recording.log("chat", rr.TextLog(f"{role}: {says[role][i]}", level=rr.TextLogLevel.INFO))
        if checks[i] != previous_check:
            level = rr.TextLogLevel.WARN if checks[i] in ("failure", None) else rr.TextLogLevel.INFO
            recording.log("task_check", rr.TextLog(f"task check: {checks[i]}", level=level))
            previous_check = checks[i]
    if end.success_step is not None:
        recording.set_time("step", sequence=int(end.success_step))
        recording.log("task_check", rr.TextLog(f"human verdict: {end.verdict} at step {end.success_step}"))
    recording.flush()
    recording.disconnect()


def _prompt_line(prompt: str, modifier: str) -> str:
    """Returns the header's prompt in Markdown: bold, its modifier after it; "no prompt" for free play (an
    empty prompt in bold would show as `****`)."""
    if not prompt:
        return "no prompt" + (f" (modifier: {modifier})" if modifier else "")
    return f"**{prompt}** {modifier}".rstrip()
