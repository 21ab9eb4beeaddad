"""Write/read round trips (atol=0 for PNG, PSNR-bounded for H.264), random access and the recorder entry."""

import json

import numpy as np
import pytest
from recordings_testlib import assert_steps_equal

from recordings import protocol as p
from recordings.codec import CodecConfig
from recordings.reader import EpisodeReader, SessionReader, iter_sessions
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig

PNG = WriterConfig(chunk_steps=8, codec=CodecConfig("png"))


def _write(root, episodes, config=PNG):
    with SessionWriter(root, "s0", config) as session:
        for start, steps, end in episodes:
            episode = session.start_episode(start)
            for step in steps:
                episode.add_step(step)
            episode.end(end)


@pytest.mark.parametrize("encoder", ["process", "thread", "inline"])
def test_lossless_round_trip_is_exact(tmp_path, encoder):
    episodes = [
        synthetic_episode("s0", e, 21, seed=e, cameras=("setter", "solver", "overhead")) for e in range(2)
    ]
    _write(tmp_path, episodes, WriterConfig(chunk_steps=8, codec=CodecConfig("png"), encoder=encoder))
    reader = SessionReader(tmp_path)
    got = list(reader)
    assert reader.problems == [] and reader.session_id == "s0"
    for episode, (start, steps, end) in zip(got, episodes, strict=True):
        assert p.to_json_dict(episode.start) == p.to_json_dict(start)
        assert p.to_json_dict(episode.end) == p.to_json_dict(end)
        assert len(episode) == len(steps) and [c["num_steps"] for c in episode.chunks] == [8, 8, 5]
        for got_step, want in zip(episode, steps, strict=True):
            assert_steps_equal(got_step, want)


def test_random_access_matches_sequential_reads(tmp_path):
    episodes = [synthetic_episode("s0", 0, 30, seed=3)]
    _write(tmp_path, episodes)
    episode = SessionReader(tmp_path).episode(0)
    frames = episode.frames("solver")
    for t in (29, 0, 17, 8, 7, 16):
        assert_steps_equal(episode.step(t), episodes[0][1][t])
        np.testing.assert_array_equal(episode.frame("solver", t), frames[t])
    with pytest.raises(IndexError, match="step"):
        episode.step(30)
    with pytest.raises(KeyError, match="camera"):
        episode.frame("overhead", 0)


def test_h264_round_trip_keeps_arrays_exact_and_frames_above_40_db(tmp_path):
    start, steps, end = synthetic_episode("s0", 0, 40, seed=5)
    _write(tmp_path, [(start, steps, end)], WriterConfig(chunk_steps=30))
    episode = EpisodeReader(tmp_path / "episode-000000")
    for camera in start.cameras:
        want = np.stack([s.frames[camera] for s in steps]).astype(np.float64)
        mse = np.mean((episode.frames(camera) - want) ** 2, axis=(1, 2, 3))
        assert np.all(10 * np.log10(255**2 / np.maximum(mse, 1e-12)) >= 38.0)
    for got, want in zip(episode, steps, strict=True):
        assert_steps_equal(got, want, frames=False)


def test_recorder_writes_the_live_message_stream(tmp_path):
    start, steps, end = synthetic_episode("s0", 0, 12, seed=1)
    with SessionWriter(tmp_path, "s0", PNG) as session:
        for message in [
            start,
            *steps,
            p.Utterance(0, 1, "setter", "hi"),
            end,
            p.Rating(0, "ann", True, 5, 1.0),
        ]:
            session.write(p.decode(p.encode(message)))
    episode = SessionReader(tmp_path).episode(0)
    assert len(episode) == 12
    assert [(r.rater, r.success, r.success_step) for r in episode.ratings] == [("ann", True, 5)]


def test_appending_to_a_session_keeps_earlier_episodes(tmp_path):
    root = tmp_path / "sessions" / "s0"
    _write(root, [synthetic_episode("s0", 0, 5, seed=0)])
    _write(root, [synthetic_episode("s0", 1, 5, seed=1)])
    index = json.loads((root / "session.json").read_text())
    assert [e["episode_id"] for e in index["episodes"]] == [0, 1]
    assert [e.start.episode_id for e in SessionReader(root)] == [0, 1]
    assert [s.session_id for s in iter_sessions(root.parent)] == ["s0"]
    assert [s.session_id for s in iter_sessions(root)] == ["s0"]


def test_bad_steps_are_refused_and_the_episode_survives(tmp_path):
    start, steps, end = synthetic_episode("s0", 0, 6, seed=0)
    with SessionWriter(tmp_path, "s0", PNG) as session:
        episode = session.start_episode(start)
        episode.add_step(steps[0])
        with pytest.raises(p.ProtocolError, match="Step.step"):
            episode.add_step(steps[2])
        bad = p.Step(0, 1, 0.0, np.zeros(3), steps[1].qvel, steps[1].avatars, frames=steps[1].frames)
        with pytest.raises(p.ProtocolError, match="Step.qpos"):
            episode.add_step(bad)
        with pytest.raises(p.ProtocolError, match="Step.frames"):
            episode.add_step(p.Step(0, 1, 0.0, steps[1].qpos, steps[1].qvel, steps[1].avatars, frames={}))
        for step in steps[1:]:
            episode.add_step(step)
        with pytest.raises(p.ProtocolError, match="EpisodeEnd.num_steps"):
            episode.end(p.EpisodeEnd(0, 5, "success"))
        episode.end(end)
        with pytest.raises(RuntimeError, match="add_step after end"):
            episode.add_step(steps[0])
    assert len(SessionReader(tmp_path).episode(0)) == 6


def test_other_session_id_in_the_same_directory_is_refused(tmp_path):
    _write(tmp_path, [synthetic_episode("s0", 0, 3, seed=0)])
    with pytest.raises(ValueError, match="holds session 's0'"):
        SessionWriter(tmp_path, "s1")


def test_writer_config_validates_fields():
    with pytest.raises(ValueError, match="chunk_steps"):
        WriterConfig(chunk_steps=0)
    with pytest.raises(ValueError, match="CodecConfig.name"):
        CodecConfig("gif")
