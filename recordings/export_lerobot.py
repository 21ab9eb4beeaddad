"""`playroom export lerobot`: recorded episodes as a LeRobotDataset v3.0 directory.

Layout (LeRobot's documented v3.0 format, `lerobot/datasets/utils.py`):

    meta/info.json                                   codebase_version "v3.0", features, paths, totals
    meta/stats.json                                  per-feature min/max/mean/std/count
    meta/tasks.parquet                               task_index per task string (a pandas index "task")
    meta/episodes/chunk-000/file-000.parquet         one row per episode: lengths, file and video offsets
    data/chunk-000/file-000.parquet                  one row per frame
    videos/observation.images.<camera>/chunk-000/file-000.mp4   all episodes back to back per camera

The task of an episode is its instruction: the setter's first utterance, or the prompt if none was said.
Actions are the exported role's (move index, look yaw/pitch rates, grab), its pose is the state.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from recordings.protocol import ROLES
from recordings.reader import EpisodeReader
from recordings.schema import fixed_column

CODEBASE_VERSION = "v3.0"
CHUNK_FILE = "chunk-{chunk_index:03d}/file-{file_index:03d}"
DATA_PATH = "data/" + CHUNK_FILE + ".parquet"
VIDEO_PATH = "videos/{video_key}/" + CHUNK_FILE + ".mp4"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE + ".parquet"
TASKS_PATH = "meta/tasks.parquet"
ACTION_NAMES = ["move", "look_yaw", "look_pitch", "grab"]
STATE_NAMES = ["x_m", "y_m", "z_m", "yaw_rad", "pitch_rad"]


@dataclass(frozen=True)
class LeRobotExportConfig:
    """What the LeRobot export writes."""

    role: str = "solver"
    """Whose actions and pose are exported ("setter" or "solver"); every camera is exported as video."""
    fps: int = 30
    """Frames per second recorded in info.json and the videos (the Playroom's control rate)."""
    crf: int = 12
    """libx264 quality of the exported videos (yuv420p, the pixel format LeRobot's decoders expect)."""
    robot_type: str = "playroom_avatar"
    """info.json robot_type."""

    def __post_init__(self) -> None:
        if self.role not in ROLES:
            raise ValueError(f"LeRobotExportConfig.role: expected one of {ROLES}, got {self.role!r}")
        if self.fps < 1:
            raise ValueError(f"LeRobotExportConfig.fps: expected >= 1, got {self.fps}")


def instruction(episode: EpisodeReader) -> str:
    """Returns the episode's instruction: the setter's first utterance, else the prompt."""
    for said in episode.table(["setter.say"]).column("setter.say").to_pylist():
        if said:
            return said
    return f"{episode.start.prompt} {episode.start.modifier}".strip()


def _stats(values: np.ndarray) -> dict[str, list]:
    """Returns LeRobot's per-feature statistics of (N, D) values."""
    return {
        "min": values.min(axis=0).tolist(),
        "max": values.max(axis=0).tolist(),
        "mean": values.mean(axis=0).tolist(),
        "std": values.std(axis=0).tolist(),
        "count": [len(values)],
    }


def _image_stats(frames: np.ndarray) -> dict[str, list]:
    """Returns per-channel statistics of uint8 (N, H, W, 3) frames in [0, 1], shaped (3, 1, 1) as LeRobot's."""
    x = frames.reshape(-1, 3).astype(np.float64) / 255.0

    def shaped(v: np.ndarray) -> list:
        return v.reshape(3, 1, 1).tolist()

    return {
        "min": shaped(x.min(axis=0)),
        "max": shaped(x.max(axis=0)),
        "mean": shaped(x.mean(axis=0)),
        "std": shaped(x.std(axis=0)),
        "count": [len(frames)],
    }


class _VideoFile:
    """One camera's mp4 with every episode back to back; frame i has pts i / fps."""

    def __init__(self, path: Path, width: int, height: int, config: LeRobotExportConfig) -> None:
        import av

        path.parent.mkdir(parents=True, exist_ok=True)
        self._container = av.open(str(path), "w")
        # No B-frames: readers that stream the video natively (Rerun's LeRobot reader) need no transcode.
        options = {"crf": str(config.crf), "g": str(2 * config.fps), "bf": "0", "forced-idr": "1"}
        self._stream = self._container.add_stream("libx264", rate=config.fps, options=options)
        self._stream.width, self._stream.height = width, height
        self._stream.pix_fmt = "yuv420p"
        self._stream.time_base = Fraction(1, config.fps)
        self.frames_written = 0

    def add(self, frames: np.ndarray) -> None:
        import av

        for i, frame in enumerate(frames):
            video_frame = av.VideoFrame.from_ndarray(frame, format="rgb24")
            video_frame.pts = self.frames_written
            if i == 0:  # every episode starts on a keyframe, so its window decodes on its own
                video_frame.pict_type = av.video.frame.PictureType.I
            for packet in self._stream.encode(video_frame):
                self._container.mux(packet)
            self.frames_written += 1

    def close(self) -> None:
        for packet in self._stream.encode():
            self._container.mux(packet)
        self._container.close()


def _tasks_table(tasks: list[str]) -> pa.Table:
    """Returns meta/tasks.parquet: what pandas writes for a frame indexed by "task" with a task_index column."""
    table = pa.table(
        {"task_index": pa.array(range(len(tasks)), pa.int64()), "task": pa.array(tasks, pa.string())}
    )
    pandas_meta = {
        "index_columns": ["task"],
        "column_indexes": [
            {
                "name": None,
                "field_name": None,
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": None,
            }
        ],
        "columns": [
            {
                "name": "task_index",
                "field_name": "task_index",
                "pandas_type": "int64",
                "numpy_type": "int64",
                "metadata": None,
            },
            {
                "name": "task",
                "field_name": "task",
                "pandas_type": "unicode",
                "numpy_type": "object",
                "metadata": None,
            },
        ],
        "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": "2.2.0",
    }
    return table.replace_schema_metadata({"pandas": json.dumps(pandas_meta)})


def export_lerobot(
    episodes: list[EpisodeReader], out: str | Path, config: LeRobotExportConfig | None = None
) -> Path:
    """Writes `episodes` as a LeRobotDataset v3.0 at `out` (which must not exist yet); returns `out`."""
    config = config or LeRobotExportConfig()
    out = Path(out)
    if out.exists():
        raise FileExistsError(f"out: {out} exists; LeRobot datasets are written into a new directory")
    if not episodes:
        raise ValueError("episodes: nothing to export (no readable episodes)")
    first = episodes[0].start
    cameras = first.cameras
    height, width = first.frame_height, first.frame_width
    for episode in episodes:
        if episode.start.cameras != cameras or (episode.start.frame_height, episode.start.frame_width) != (
            height,
            width,
        ):
            raise ValueError(
                f"episodes: {episode.path} has cameras {episode.start.cameras} at "
                f"{episode.start.frame_width}x{episode.start.frame_height}; expected {cameras} at {width}x{height}"
            )
    video_keys = [f"observation.images.{camera}" for camera in cameras]
    locate = {"chunk_index": 0, "file_index": 0}
    videos = {
        key: _VideoFile(out / VIDEO_PATH.format(video_key=key, **locate), width, height, config)
        for key in video_keys
    }
    tasks: list[str] = []
    data_tables, episode_rows = [], []
    all_state, all_action, image_stats = [], [], {key: [] for key in video_keys}
    index = 0
    role = config.role
    for episode_index, episode in enumerate(episodes):
        table = episode.table()
        n = table.num_rows
        task = instruction(episode)
        if task not in tasks:
            tasks.append(task)
        look = fixed_column(table, f"{role}.look", "<f4")
        action = np.column_stack(
            [
                table.column(f"{role}.move").to_numpy().astype(np.float32),
                look,
                table.column(f"{role}.grab").to_numpy(zero_copy_only=False).astype(np.float32),
            ]
        )  # (N, 4)
        state = np.column_stack(
            [
                fixed_column(table, f"{role}.pos_m", "<f4"),
                table.column(f"{role}.yaw_rad").to_numpy(),
                table.column(f"{role}.pitch_rad").to_numpy(),
            ]
        ).astype(np.float32)  # (N, 5)
        timestamp = (np.arange(n) / config.fps).astype(np.float32)
        columns = {
            "observation.state": pa.FixedSizeListArray.from_arrays(pa.array(state.ravel()), 5),
            "action": pa.FixedSizeListArray.from_arrays(pa.array(action.ravel()), 4),
            "timestamp": pa.array(timestamp),
            "frame_index": pa.array(np.arange(n, dtype=np.int64)),
            "episode_index": pa.array(np.full(n, episode_index, np.int64)),
            "index": pa.array(np.arange(index, index + n, dtype=np.int64)),
            "task_index": pa.array(np.full(n, tasks.index(task), np.int64)),
        }
        data_tables.append(pa.table(columns))
        row = {
            "episode_index": episode_index,
            "tasks": [task],
            "length": n,
            "data/chunk_index": 0,
            "data/file_index": 0,
            "dataset_from_index": index,
            "dataset_to_index": index + n,
        }
        for camera, key in zip(cameras, video_keys, strict=True):
            frames = episode.frames(camera)  # (N, H, W, 3)
            start_s = videos[key].frames_written / config.fps
            videos[key].add(frames)
            row |= {
                f"videos/{key}/chunk_index": 0,
                f"videos/{key}/file_index": 0,
                f"videos/{key}/from_timestamp": start_s,
                f"videos/{key}/to_timestamp": start_s + n / config.fps,
            }
            stats = _image_stats(frames)
            image_stats[key].append((stats, frames[:: max(1, n // 100)]))
            row |= {f"stats/{key}/{name}": value for name, value in stats.items()}
        row |= {"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0}
        for name, values in (
            ("observation.state", state),
            ("action", action),
            ("timestamp", timestamp[:, None]),
        ):
            row |= {f"stats/{name}/{stat}": value for stat, value in _stats(values).items()}
        episode_rows.append(row)
        all_state.append(state)
        all_action.append(action)
        index += n
    for video in videos.values():
        video.close()

    data_path = out / DATA_PATH.format(**locate)
    data_path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.concat_tables(data_tables), data_path)
    episodes_path = out / EPISODES_PATH.format(**locate)
    episodes_path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.Table.from_pylist(episode_rows), episodes_path)
    pq.write_table(_tasks_table(tasks), out / TASKS_PATH)

    stats = {
        "observation.state": _stats(np.concatenate(all_state)),
        "action": _stats(np.concatenate(all_action)),
    }
    for key in video_keys:
        stats[key] = _image_stats(np.concatenate([sample for _, sample in image_stats[key]]))
        stats[key]["count"] = [index]
    (out / "meta" / "stats.json").write_text(json.dumps(stats, indent=1))
    info = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": config.robot_type,
        "total_episodes": len(episodes),
        "total_frames": index,
        "total_tasks": len(tasks),
        "chunks_size": 1000,
        "data_files_size_in_mb": 100,
        "video_files_size_in_mb": 200,
        "fps": config.fps,
        "splits": {"train": f"0:{len(episodes)}"},
        "data_path": DATA_PATH,
        "video_path": VIDEO_PATH,
        "features": _features(video_keys, height, width, config.fps),
    }
    (out / "meta" / "info.json").write_text(json.dumps(info, indent=4))
    return out


def _features(video_keys: list[str], height: int, width: int, fps: int) -> dict:
    """Returns info.json's features: the videos, state, action and LeRobot's five default features."""
    features: dict = {}
    for key in video_keys:
        features[key] = {
            "dtype": "video",
            "shape": [height, width, 3],
            "names": ["height", "width", "channels"],
            "info": {
                "video.height": height,
                "video.width": width,
                "video.codec": "h264",
                "video.pix_fmt": "yuv420p",
                "video.is_depth_map": False,
                "video.fps": fps,
                "video.channels": 3,
                "has_audio": False,
            },
        }
    features["observation.state"] = {"dtype": "float32", "shape": [5], "names": STATE_NAMES}
    features["action"] = {"dtype": "float32", "shape": [4], "names": ACTION_NAMES}
    features |= {
        "timestamp": {"dtype": "float32", "shape": [1], "names": None},
        "frame_index": {"dtype": "int64", "shape": [1], "names": None},
        "episode_index": {"dtype": "int64", "shape": [1], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "task_index": {"dtype": "int64", "shape": [1], "names": None},
    }
    return features
