"""Unroll preprocessing on hand-built trajectories: no-op condensation, word smearing, stride, boundaries."""

import numpy as np
import pytest

from recordings.codec import CodecConfig
from recordings.reader import SessionReader
from recordings.synthetic import synthetic_episode
from recordings.unroll import (
    Trajectory,
    UnrollConfig,
    apply_stride,
    condense_noops,
    episode_unrolls,
    iter_unrolls,
    noop_mask,
    preprocess,
    smear_words,
)
from recordings.writer import SessionWriter, WriterConfig


def _traj(moves, words=None, heard=None, episode_id=0, grab=None):
    n = len(moves)
    frames = np.zeros((n, 2, 3, 3), np.uint8)
    frames[:, 0, 0, 0] = np.arange(n)  # frame t is tagged with t
    return Trajectory(
        frames=frames,
        move=np.array(moves, np.int8),
        look=np.zeros((n, 2), np.float32),
        grab=np.zeros(n, bool) if grab is None else np.array(grab),
        word=np.array(words or [""] * n, object),
        heard=np.array(heard or [""] * n, object),
        visible=np.full((n, 4), -1, np.int16),
        step=np.arange(n, dtype=np.int64),
        episode_id=episode_id,
        prompt="lift",
        modifier="",
    )


def test_noop_runs_are_condensed_to_two():
    traj = condense_noops(_traj([1, 0, 0, 0, 0, 2, 0, 3, 0, 0, 0]))
    assert traj.step.tolist() == [0, 1, 2, 5, 6, 7, 8, 9]
    assert traj.frames[:, 0, 0, 0].tolist() == [0, 1, 2, 5, 6, 7, 8, 9]  # observations follow their actions


def test_look_grab_words_and_heard_text_are_not_noops():
    traj = _traj([0] * 5, words=["", "", "hi", "", ""], heard=["", "", "", "go", ""], grab=[0, 1, 0, 0, 0])
    traj = Trajectory(
        **{**traj.__dict__, "look": np.array([[0, 0], [0, 0], [0, 0], [0, 0], [0.5, 0]], np.float32)}
    )
    assert noop_mask(traj).tolist() == [True, False, False, False, False]


def test_words_are_smeared_one_per_step_from_emission():
    words = ["", "lift the duck", "", "", "", "", "ok", "now", ""]
    got = smear_words(_traj([0] * 9, words=words)).word.tolist()
    # A second utterance while the first is still being smeared waits its turn.
    assert got == ["", "lift", "the", "duck", "", "", "ok", "now", ""]
    assert smear_words(_traj([0] * 4, words=["a b c d e", "", "x", ""])).word.tolist() == ["a", "b", "c", "d"]


def test_smearing_happens_before_condensation_so_no_word_is_lost():
    traj = preprocess(_traj([0] * 8, words=["", "", "", "put it down", "", "", "", ""]), UnrollConfig())
    assert traj.word.tolist() == ["", "", "put", "it", "down", "", ""]
    assert traj.step.tolist() == [0, 1, 3, 4, 5, 6, 7]


def test_stride_two_merge_merges_pairs():
    traj = _traj([0, 4, 2, 0, 0, 0, 1], words=["", "hi", "", "", "", "", ""], grab=[0, 0, 0, 1, 0, 0, 0])
    got = apply_stride(traj, 2, "merge")
    assert got.step.tolist() == [0, 2, 4]
    assert got.move.tolist() == [4, 2, 0] and got.grab.tolist() == [False, True, False]
    assert got.word.tolist() == ["hi", "", ""]


def test_stride_skip_keeps_every_other_observation_and_its_own_action():
    # The paper's: "every other observation and original action". Motor actions of the dropped steps are
    # gone (a grab on step 3 too); words said or heard there are joined onto the kept step.
    traj = _traj(
        [0, 4, 2, 0, 0, 0, 1],
        words=["", "hi", "", "", "", "", ""],
        heard=["", "", "", "lift the", "duck", "", ""],
        grab=[0, 0, 0, 1, 0, 0, 0],
    )
    traj = Trajectory(**{**traj.__dict__, "look": np.arange(14, dtype=np.float32).reshape(7, 2)})
    got = apply_stride(traj, 2, "skip")
    assert got.step.tolist() == [0, 2, 4, 6]  # the odd last step's group keeps its first step
    assert got.frames[:, 0, 0, 0].tolist() == [0, 2, 4, 6]
    assert got.move.tolist() == [0, 2, 0, 1] and got.grab.tolist() == [False] * 4
    assert got.look.tolist() == [[0, 1], [4, 5], [8, 9], [12, 13]]
    assert got.word.tolist() == ["hi", "", "", ""]
    assert got.heard.tolist() == ["", "lift the", "duck", ""]
    three = apply_stride(traj, 3, "skip")
    assert three.step.tolist() == [0, 3, 6] and three.heard.tolist() == ["", "lift the duck", ""]
    assert apply_stride(traj, 1, "skip").step.tolist() == list(range(7))


def test_the_unroll_config_strides_by_skipping_unless_told_to_merge():
    traj = _traj([0, 2, 0, 4, 0, 6])
    assert UnrollConfig().stride_mode == "skip"
    keep = {"condense_noops": False}
    assert preprocess(traj, UnrollConfig(stride=2, **keep)).move.tolist() == [0, 0, 0]
    assert preprocess(traj, UnrollConfig(stride=2, stride_mode="merge", **keep)).move.tolist() == [2, 4, 6]
    assert preprocess(traj, UnrollConfig(stride=3, **keep)).step.tolist() == [0, 3]
    with pytest.raises(ValueError, match="stride_mode"):
        UnrollConfig(stride=2, stride_mode="mean")
    with pytest.raises(ValueError, match="stride: 3 with stride_mode 'merge'"):
        UnrollConfig(stride=3, stride_mode="merge")
    with pytest.raises(ValueError, match="stride"):
        UnrollConfig(stride=0)


def test_unrolls_are_fixed_length_with_boundaries_and_padding():
    config = UnrollConfig(length=4, condense_noops=False)
    trajs = [_traj([1] * 6, episode_id=0), _traj([2] * 3, episode_id=1)]
    unrolls = list(iter_unrolls(trajs, config))
    assert len(unrolls) == 3
    assert [u.first.tolist() for u in unrolls] == [
        [True, False, False, False],
        [False, False, True, False],
        [False, False, False, False],
    ]
    assert unrolls[1].episode_id.tolist() == [0, 0, 1, 1]
    assert unrolls[1].source.tolist() == [0, 0, 1, 1] and unrolls[2].source.tolist() == [1, -1, -1, -1]
    # episode ids repeat across runs; the source position does not
    again = list(iter_unrolls([_traj([1] * 3, episode_id=0), _traj([1] * 3, episode_id=0)], config))
    assert again[0].episode_id.tolist() == [0, 0, 0, 0] and again[0].source.tolist() == [0, 0, 0, 1]
    assert unrolls[2].valid.tolist() == [True, False, False, False]
    assert unrolls[2].step.tolist() == [2, -1, -1, -1]
    assert all(u.frames.shape == (4, 2, 3, 3) and u.move.dtype == np.int8 for u in unrolls)
    assert unrolls[1].frames[:, 0, 0, 0].tolist() == [4, 5, 0, 1]


def test_tokenizer_maps_words_to_ids():
    vocab = {"": 0, "lift": 1, "it": 2}
    trajs = [_traj([1, 1, 1], words=["lift it", "", ""])]
    (unroll,) = iter_unrolls(
        (preprocess(t, UnrollConfig()) for t in trajs), UnrollConfig(length=4), vocab.__getitem__
    )
    assert unroll.word.tolist() == [1, 2, 0, 0] and unroll.word.dtype == np.int64


def test_recorded_episodes_become_unrolls(tmp_path):
    with SessionWriter(tmp_path, "s0", WriterConfig(codec=CodecConfig("png"))) as session:
        for e in range(2):
            start, steps, end = synthetic_episode("s0", e, 40, seed=e)
            episode = session.start_episode(start)
            for step in steps:
                episode.add_step(step)
            episode.end(end)
    config = UnrollConfig(length=10, role="setter")
    unrolls = list(episode_unrolls(SessionReader(tmp_path), config))
    assert sum(u.first.sum() for u in unrolls) == 2
    words = [w for u in unrolls for w in u.word[u.valid]]
    assert words[:5] == ["", "lift", "the", "yellow", "duck"]
    assert all(p == "Ask the other player to lift something." for u in unrolls for p in u.prompt[u.valid])
    solver = list(episode_unrolls(SessionReader(tmp_path), UnrollConfig(length=10, role="solver")))
    heard = [h for u in solver for h in u.heard[u.valid] if h]
    assert heard == ["lift the yellow duck", "lift the yellow duck"]
    assert all(p == "" for u in solver for p in u.prompt)


def test_config_validates_fields():
    with pytest.raises(ValueError, match="UnrollConfig.role"):
        UnrollConfig(role="referee")
    with pytest.raises(ValueError, match="UnrollConfig.stride"):
        UnrollConfig(stride=3, stride_mode="merge")
