"""The on-disk session format: file names, the per-step Arrow schema, and the JSON headers.

A session directory (format `FORMAT_VERSION`, documented in docs/recordings.md):

    SESSION/
      session.json                    index of finished episodes; replaced atomically, written last
      episode-000000/                 a finished episode (renamed from episode-000000.partial/ when done)
        episode.json                  header: start, end, codec, chunk list with SHA-256 of every chunk
        chunk-000000.arrow            Arrow IPC file: up to `chunk_steps` rows of `step_schema`
        ratings.json                  optional; replaced atomically on each new rating
      episode-000001.partial/         an episode being written (or cut off by a crash: `repair` finishes it)
        start.json                    the EpisodeStart message and codec, written first
        chunk-000000.arrow ...        each chunk written to a .tmp file, fsynced, then renamed

The rows of a chunk are the `protocol.Step` messages of its steps, one column per field (avatar fields
prefixed by role, frames as one codec packet per row and camera).
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from recordings.protocol import PROTOCOL_VERSION, ROLES, AvatarState, EpisodeStart, Step

FORMAT_VERSION = 1
SESSION_FORMAT = "playroom-session"
EPISODE_FORMAT = "playroom-episode"
SESSION_INDEX = "session.json"
EPISODE_HEADER = "episode.json"
START_HEADER = "start.json"
RATINGS = "ratings.json"
PARTIAL_SUFFIX = ".partial"


class FormatError(ValueError):
    """A file of a session does not follow the format; the text names the file and the problem."""


def episode_dir_name(episode_id: int) -> str:
    """Returns the directory name of a finished episode."""
    return f"episode-{episode_id:06d}"


_EPISODE_DIR = re.compile(r"episode-\d{6}")
_PARTIAL_DIR = re.compile(r"episode-\d{6}" + re.escape(PARTIAL_SUFFIX))


def episode_dirs(root: Path) -> list[Path]:
    """Returns the finished episode directories of a session, in id order."""
    return sorted(p for p in root.iterdir() if _EPISODE_DIR.fullmatch(p.name) and p.is_dir())


def partial_episode_dirs(root: Path) -> list[Path]:
    """Returns the unfinished (`.partial`) episode directories of a session."""
    return sorted(p for p in root.iterdir() if _PARTIAL_DIR.fullmatch(p.name) and p.is_dir())


def chunk_file_name(index: int) -> str:
    """Returns the file name of an episode's chunk."""
    return f"chunk-{index:06d}.arrow"


def step_schema(start: EpisodeStart) -> pa.Schema:
    """Returns the Arrow schema of the per-step table of an episode."""
    fields = [
        pa.field("step", pa.int64(), nullable=False),
        pa.field("sim_time_s", pa.float64(), nullable=False),
        pa.field("qpos", pa.list_(pa.float64(), start.nq), nullable=False),
        pa.field("qvel", pa.list_(pa.float64(), start.nv), nullable=False),
        pa.field("task_check", pa.string()),
    ]
    for role in ROLES:
        fields += [
            pa.field(f"{role}.move", pa.int8(), nullable=False),
            pa.field(f"{role}.look", pa.list_(pa.float32(), 2), nullable=False),
            pa.field(f"{role}.grab", pa.bool_(), nullable=False),
            pa.field(f"{role}.say", pa.string(), nullable=False),
            pa.field(f"{role}.held", pa.int16(), nullable=False),
            pa.field(f"{role}.pos_m", pa.list_(pa.float32(), 3), nullable=False),
            pa.field(f"{role}.yaw_rad", pa.float32(), nullable=False),
            pa.field(f"{role}.pitch_rad", pa.float32(), nullable=False),
            pa.field(f"{role}.visible", pa.list_(pa.int16()), nullable=False),
        ]
    fields += [pa.field(f"frame.{camera}", pa.binary(), nullable=False) for camera in start.cameras]
    return pa.schema(fields, metadata={"format_version": str(FORMAT_VERSION)})


def _fixed(values: list[np.ndarray], dtype: str, width: int, arrow_type: pa.DataType) -> pa.Array:
    flat = np.concatenate(values).astype(dtype, copy=False) if values else np.zeros(0, dtype)
    return pa.FixedSizeListArray.from_arrays(pa.array(flat, arrow_type), width)


def steps_to_table(start: EpisodeStart, steps: list[Step], packets: dict[str, list[bytes]]) -> pa.Table:
    """Returns the chunk table of `steps`, with `packets[camera][i]` the encoded frame of step i."""
    columns: dict[str, Any] = {
        "step": pa.array([s.step for s in steps], pa.int64()),
        "sim_time_s": pa.array([s.sim_time_s for s in steps], pa.float64()),
        "qpos": _fixed([s.qpos for s in steps], "<f8", start.nq, pa.float64()),
        "qvel": _fixed([s.qvel for s in steps], "<f8", start.nv, pa.float64()),
        "task_check": pa.array([s.task_check for s in steps], pa.string()),
    }
    for role in ROLES:
        avatars = [s.avatars[role] for s in steps]
        columns[f"{role}.move"] = pa.array([a.move for a in avatars], pa.int8())
        columns[f"{role}.look"] = _fixed([a.look for a in avatars], "<f4", 2, pa.float32())
        columns[f"{role}.grab"] = pa.array([a.grab for a in avatars], pa.bool_())
        columns[f"{role}.say"] = pa.array([a.say for a in avatars], pa.string())
        columns[f"{role}.held"] = pa.array([a.held for a in avatars], pa.int16())
        columns[f"{role}.pos_m"] = _fixed([a.pos_m for a in avatars], "<f4", 3, pa.float32())
        columns[f"{role}.yaw_rad"] = pa.array([a.yaw_rad for a in avatars], pa.float32())
        columns[f"{role}.pitch_rad"] = pa.array([a.pitch_rad for a in avatars], pa.float32())
        offsets = np.cumsum([0] + [len(a.visible) for a in avatars], dtype=np.int32)
        visible = np.concatenate([a.visible for a in avatars]) if avatars else np.zeros(0, np.int16)
        columns[f"{role}.visible"] = pa.ListArray.from_arrays(
            pa.array(offsets), pa.array(visible, pa.int16())
        )
    for camera in start.cameras:
        columns[f"frame.{camera}"] = pa.array(packets[camera], pa.binary())
    return pa.Table.from_pydict(columns, schema=step_schema(start))


def fixed_column(table: pa.Table, name: str, dtype: str) -> np.ndarray:
    """Returns a fixed-size-list column as a (rows, width) array."""
    column = table.column(name).combine_chunks()
    width = column.type.list_size
    return (
        column.flatten().to_numpy(zero_copy_only=False).astype(dtype, copy=False).reshape(len(column), width)
    )


def table_to_steps(start: EpisodeStart, table: pa.Table, frames: dict[str, np.ndarray]) -> list[Step]:
    """Returns the Step messages of a chunk table; `frames[camera]` is (rows, H, W, 3) decoded frames."""
    qpos, qvel = fixed_column(table, "qpos", "<f8"), fixed_column(table, "qvel", "<f8")
    cols = {
        name: table.column(name).to_pylist() for name in table.column_names if not name.startswith("frame.")
    }
    per_role = {}
    for role in ROLES:
        look = fixed_column(table, f"{role}.look", "<f4")
        pos = fixed_column(table, f"{role}.pos_m", "<f4")
        per_role[role] = [
            AvatarState(
                move=cols[f"{role}.move"][i],
                look=look[i],
                grab=cols[f"{role}.grab"][i],
                say=cols[f"{role}.say"][i],
                held=cols[f"{role}.held"][i],
                pos_m=pos[i],
                yaw_rad=cols[f"{role}.yaw_rad"][i],
                pitch_rad=cols[f"{role}.pitch_rad"][i],
                visible=np.array(cols[f"{role}.visible"][i], np.int16),
            )
            for i in range(table.num_rows)
        ]
    return [
        Step(
            episode_id=start.episode_id,
            step=cols["step"][i],
            sim_time_s=cols["sim_time_s"][i],
            qpos=qpos[i],
            qvel=qvel[i],
            avatars={role: per_role[role][i] for role in ROLES},
            task_check=cols["task_check"][i],
            frames={camera: frames[camera][i] for camera in frames},
        )
        for i in range(table.num_rows)
    ]


def write_atomic(path: Path, data: bytes) -> None:
    """Writes `data` to `path` durably: a temporary file, fsync, rename, then fsync of the directory."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    fsync_dir(path.parent)


def fsync_dir(path: Path) -> None:
    """Makes a directory's entries (new or renamed files) durable."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def dump_json(value: Any) -> bytes:
    """Returns `value` as indented UTF-8 JSON."""
    return (json.dumps(value, indent=1, allow_nan=True) + "\n").encode()


def load_json(path: Path, expect_format: str | None = None) -> dict[str, Any]:
    """Returns the JSON object in `path`, checking its format and version; raises FormatError naming it."""
    try:
        value = json.loads(path.read_bytes())
    except FileNotFoundError as exc:
        raise FormatError(f"{path}: missing") from exc
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FormatError(f"{path}: not valid JSON ({exc})") from exc
    if not isinstance(value, dict):
        raise FormatError(f"{path}: expected a JSON object")
    if expect_format is not None:
        if value.get("format") != expect_format:
            raise FormatError(f"{path}: format: expected {expect_format!r}, got {value.get('format')!r}")
        if value.get("format_version") != FORMAT_VERSION:
            raise FormatError(
                f"{path}: format_version: this build reads version {FORMAT_VERSION}, got "
                f"{value.get('format_version')!r}; upgrade playroom to read it"
            )
        if value.get("protocol_version", PROTOCOL_VERSION) != PROTOCOL_VERSION:
            raise FormatError(
                f"{path}: protocol_version: expected {PROTOCOL_VERSION}, "
                f"got {value.get('protocol_version')!r}"
            )
    return value
