"""The LeRobot export follows the documented v3.0 layout field by field, and Rerun's LeRobot reader reads it."""

import json

import av
import numpy as np
import pyarrow.parquet as pq
import pytest
from rerun.experimental import LeRobotReader

from recordings.codec import CodecConfig
from recordings.export_lerobot import export_lerobot
from recordings.reader import SessionReader
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig

LENGTHS = (20, 13)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("lerobot")
    with SessionWriter(root / "session", "s0", WriterConfig(codec=CodecConfig("png"))) as session:
        for e, n in enumerate(LENGTHS):
            start, steps, end = synthetic_episode("s0", e, n, seed=e)
            episode = session.start_episode(start)
            for step in steps:
                episode.add_step(step)
            episode.end(end)
    episodes = list(SessionReader(root / "session"))
    return export_lerobot(episodes, root / "out"), episodes


def test_info_json_has_every_v3_field(dataset):
    out, _ = dataset
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["codebase_version"] == "v3.0"
    assert info["total_episodes"] == 2 and info["total_frames"] == sum(LENGTHS) and info["total_tasks"] == 1
    assert info["chunks_size"] == 1000 and info["fps"] == 30 and info["splits"] == {"train": "0:2"}
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    assert info["video_path"] == "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
    assert isinstance(info["data_files_size_in_mb"], int) and isinstance(info["video_files_size_in_mb"], int)
    features = info["features"]
    for name, dtype in (
        ("timestamp", "float32"),
        ("frame_index", "int64"),
        ("episode_index", "int64"),
        ("index", "int64"),
        ("task_index", "int64"),
    ):
        assert features[name] == {"dtype": dtype, "shape": [1], "names": None}
    for camera in ("setter", "solver"):
        video = features[f"observation.images.{camera}"]
        assert video["dtype"] == "video" and video["shape"] == [72, 96, 3]
        assert video["names"] == ["height", "width", "channels"]
        assert video["info"]["video.fps"] == 30 and video["info"]["video.codec"] == "h264"
        assert video["info"]["video.pix_fmt"] == "yuv420p" and video["info"]["has_audio"] is False
    assert features["action"]["shape"] == [4] and len(features["action"]["names"]) == 4
    assert features["observation.state"]["shape"] == [5]


def test_data_parquet_columns_and_indices(dataset):
    out, episodes = dataset
    data = pq.read_table(out / "data" / "chunk-000" / "file-000.parquet")
    assert set(data.column_names) == {
        "observation.state",
        "action",
        "timestamp",
        "frame_index",
        "episode_index",
        "index",
        "task_index",
    }
    assert data.num_rows == sum(LENGTHS)
    assert data.column("index").to_pylist() == list(range(sum(LENGTHS)))
    assert data.column("frame_index").to_pylist() == list(range(20)) + list(range(13))
    assert data.column("episode_index").to_pylist() == [0] * 20 + [1] * 13
    assert str(data.schema.field("timestamp").type) == "float"
    np.testing.assert_allclose(data.column("timestamp").to_numpy()[:3], [0, 1 / 30, 2 / 30], rtol=1e-6)
    moves = [row[0] for row in data.column("action").to_pylist()[:20]]
    assert moves == [s.avatars["solver"].move for s in episodes[0]]


def test_tasks_and_episodes_metadata(dataset):
    out, _ = dataset
    tasks = pq.read_table(out / "meta" / "tasks.parquet")
    assert tasks.column("task").to_pylist() == ["lift the yellow duck"] and tasks.column(
        "task_index"
    ).to_pylist() == [0]
    assert json.loads(tasks.schema.metadata[b"pandas"])["index_columns"] == ["task"]
    rows = pq.read_table(out / "meta" / "episodes" / "chunk-000" / "file-000.parquet").to_pylist()
    assert [r["episode_index"] for r in rows] == [0, 1] and [r["length"] for r in rows] == list(LENGTHS)
    assert [(r["dataset_from_index"], r["dataset_to_index"]) for r in rows] == [(0, 20), (20, 33)]
    assert rows[1]["tasks"] == ["lift the yellow duck"]
    for r in rows:
        assert (r["data/chunk_index"], r["data/file_index"]) == (0, 0)
        assert (r["meta/episodes/chunk_index"], r["meta/episodes/file_index"]) == (0, 0)
    key = "videos/observation.images.solver"
    assert (rows[1][f"{key}/from_timestamp"], rows[1][f"{key}/to_timestamp"]) == pytest.approx(
        (20 / 30, 33 / 30)
    )
    assert len(rows[0]["stats/action/mean"]) == 4
    stats = json.loads((out / "meta" / "stats.json").read_text())
    assert np.array(stats["observation.images.solver"]["mean"]).shape == (3, 1, 1)


def test_videos_hold_every_frame_at_its_timestamp(dataset):
    out, episodes = dataset
    for camera in ("setter", "solver"):
        with av.open(
            str(out / "videos" / f"observation.images.{camera}" / "chunk-000" / "file-000.mp4")
        ) as video:
            frames = list(video.decode(video=0))
        assert len(frames) == sum(LENGTHS)
        assert [round(f.time * 30) for f in frames] == list(range(sum(LENGTHS)))
        assert str(frames[20].pict_type).endswith(("I", "1"))  # episode 1 starts on a keyframe
        decoded = np.stack([f.to_ndarray(format="rgb24") for f in frames[:20]]).astype(float)
        mse = np.mean((decoded - episodes[0].frames(camera)) ** 2)
        assert 10 * np.log10(255**2 / mse) > 30


def test_rerun_lerobot_reader_reads_every_episode(dataset):
    out, _ = dataset
    reader = LeRobotReader(out)
    assert reader.episodes() == [0, 1]
    for episode in (0, 1):
        entities = {chunk.entity_path for chunk in reader.stream(episode)}
        assert {
            "/action",
            "/observation.state",
            "/observation.images.solver",
            "/observation.images.setter",
        } <= entities


def test_existing_output_is_refused(dataset, tmp_path):
    out, episodes = dataset
    with pytest.raises(FileExistsError, match="out"):
        export_lerobot(episodes, out)
    with pytest.raises(ValueError, match="episodes"):
        export_lerobot([], tmp_path / "empty")
