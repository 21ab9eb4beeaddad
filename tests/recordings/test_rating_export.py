"""Rating batches: the paper's frame truncation, the page's batch and sprite sheets, the Label Studio import,
and the stubs `/new` leaves behind, left out unless asked."""

import json
import xml.etree.ElementTree as ET

import av
import cv2
import numpy as np
import pytest
from rating_testlib import write_session

from playroom_cli.main import main
from recordings.rating_export import (
    RatingExportConfig,
    export_label_studio,
    export_rating_page,
    is_stub,
    rating_window,
)
from recordings.reader import SessionReader

HZ = 30


def test_solver_window_runs_from_the_instruction_to_5_s_after_the_first_answer():
    # Setter speaks at 100, solver answers at 400 and again at 500: steps 100..400+150 inclusive.
    assert rating_window("solver", 3600, [100, 900], [400, 500]) == range(100, 551)


def test_solver_window_is_at_most_60_s():
    assert rating_window("solver", 3600, [100], []) == range(100, 100 + 60 * HZ)
    assert rating_window("solver", 3600, [100], [2500]) == range(100, 1900)  # answer too late to matter


def test_solver_window_ignores_talk_before_the_instruction_and_stops_at_the_episode_end():
    assert rating_window("solver", 300, [100], [50, 200]) == range(100, 300)  # 200 + 150 > 300 steps
    assert rating_window("solver", 300, [100], [50, 120]) == range(100, 271)


def test_solver_window_without_an_instruction_starts_at_the_beginning():
    assert rating_window("solver", 3600, [], [10]) == range(0, 161)


def test_setter_window_ends_with_its_first_utterance_and_is_at_most_75_s():
    assert rating_window("setter", 3600, [700, 900], [800]) == range(0, 701)
    assert rating_window("setter", 3600, [2400], []) == range(0, 75 * HZ)
    assert rating_window("setter", 3600, [], []) == range(0, 75 * HZ)
    assert rating_window("setter", 100, [], []) == range(0, 100)


def test_window_rejects_an_unknown_role():
    with pytest.raises(ValueError, match="role: expected one of"):
        rating_window("referee", 10, [], [])


TALK = {
    0: {3: ("setter", "lift the duck </script><b>"), 10: ("solver", "ok"), 1: ("solver", "hi")},
    1: {5: ("setter", "go to the bed"), 20: ("solver", "there")},
    2: {2: ("setter", "what is on the table?")},
}


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    return write_session(tmp_path_factory.mktemp("rating") / "s0", "s0", (40, 30, 12), TALK)


def _page(session, out, **config):
    return export_rating_page(list(SessionReader(session)), out, RatingExportConfig(**config), str(session))


def test_page_batch_holds_each_window_utterances_and_no_prompt_for_solvers(session, tmp_path):
    batch = _page(session, tmp_path / "b", seed=1)
    assert batch == json.loads((tmp_path / "b" / "batch.json").read_text())
    by_id = {e["episode_id"]: e for e in batch["episodes"]}
    assert sorted(by_id) == [0, 1, 2]
    # Answer at 10; 5 s later is past the end (40 steps): the window runs to the end.
    assert by_id[0]["steps"] == [3, 40, 1] and by_id[0]["num_frames"] == 37
    # "hi" at step 1 came before the instruction: outside the window, not a marker.
    assert [u["text"] for u in by_id[0]["utterances"]] == ["lift the duck </script><b>", "ok"]
    assert by_id[1]["steps"] == [5, 30, 1] and by_id[2]["steps"] == [2, 12, 1]
    assert all(e["prompt"] is None and e["role"] == "solver" for e in batch["episodes"])
    html = (tmp_path / "b" / "index.html").read_text()
    assert (
        "</script><b>" not in html and "\\u003c/script>\\u003cb>" in html
    )  # the chat cannot close the script
    assert "http://" not in html and "https://" not in html  # no network, no CDN


def test_sprite_sheet_holds_exactly_the_window_frames(session, tmp_path):
    batch = _page(session, tmp_path / "b", frame_stride=2, sheet_columns=4)
    entry = next(e for e in batch["episodes"] if e["episode_id"] == 0)
    frames = SessionReader(session).episode(0).frames("solver")[3:40:2]
    sheet = cv2.imread(str(tmp_path / "b" / entry["sheet"]))[..., ::-1]
    h, w = 72, 96
    assert entry["num_frames"] == len(frames) == 19 and sheet.shape == (5 * h, 4 * w, 3)
    for i, frame in enumerate(frames):
        r, c = divmod(i, 4)
        np.testing.assert_array_equal(sheet[r * h : (r + 1) * h, c * w : (c + 1) * w], frame)


def test_order_is_shuffled_by_seed(session, tmp_path):
    def order(seed, name):
        return [e["episode_id"] for e in _page(session, tmp_path / name, seed=seed)["episodes"]]

    assert order(5, "a") == order(5, "b")
    assert len({tuple(order(s, f"s{s}")) for s in range(6)}) > 1


def test_setter_batch_shows_the_prompt_and_ends_at_the_instruction(session, tmp_path):
    batch = _page(session, tmp_path / "b", role="setter", episode_ids=(1,))
    (entry,) = batch["episodes"]
    assert entry["steps"] == [0, 6, 1] and entry["role"] == "setter"
    assert entry["prompt"] == "Ask the other player to lift something." and entry["modifier"] == "yellow duck"


def test_export_refuses_a_non_empty_directory(session, tmp_path):
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "x").write_text("keep me")
    with pytest.raises(FileExistsError, match="not empty"):
        _page(session, tmp_path / "b")
    assert (tmp_path / "b" / "x").read_text() == "keep me"


def test_label_studio_import_has_tasks_videos_and_a_timeline_config(session, tmp_path):
    out = tmp_path / "ls"
    export_label_studio(list(SessionReader(session)), out, RatingExportConfig(seed=2))
    tasks = json.loads((out / "tasks.json").read_text())
    assert isinstance(tasks, list) and len(tasks) == 3
    lengths = {0: 37, 1: 25, 2: 10}
    for task in tasks:
        data = task["data"]
        assert set(data) >= {
            "video",
            "prompt",
            "chat",
            "session_id",
            "episode_id",
            "role",
            "first_step",
            "fps",
        }
        assert data["session_id"] == "s0" and data["role"] == "solver" and data["fps"] == 30.0
        with av.open(str(out / data["video"])) as container:
            stream = container.streams.video[0]
            decoded = list(container.decode(stream))
            assert stream.codec_context.name == "h264" and (stream.width, stream.height) == (96, 72)
        assert len(decoded) == data["num_frames"] == lengths[data["episode_id"]]
    config = ET.fromstring((out / "label_config.xml").read_text())
    assert config.tag == "View"
    video = config.find("Video")
    assert (
        video.get("name") == "video" and video.get("value") == "$video" and video.get("frameRate") == "30.0"
    )
    timeline = config.find("TimelineLabels")
    assert timeline.get("toName") == "video" and [label.get("value") for label in timeline] == [
        "success here"
    ]
    choices = config.find("Choices")
    assert choices.get("toName") == "video" and choices.get("choice") == "single"
    assert [c.get("value") for c in choices] == ["success", "unsuccessful"]


def test_stubs_that_new_leaves_behind_are_left_out_unless_asked(tmp_path, capsys):
    # 1: 12 steps in which nobody spoke, as when `/new` replaces an episode at once; 3: the solver spoke but
    # no instruction came. 2 has no instruction either but lasts 5 s, and 0 is short but has one: rated.
    talk = {0: {3: ("setter", "go to the bed")}, 1: {}, 2: {}, 3: {4: ("solver", "hi")}}
    root = write_session(tmp_path / "s0", "s0", (40, 12, 5 * HZ, 30), talk)
    episodes = list(SessionReader(root))
    assert [is_stub(e) for e in episodes] == [False, True, False, True]

    def rated(out, **config):
        return sorted(e["episode_id"] for e in _page(root, tmp_path / out, **config)["episodes"])

    assert rated("default") == [0, 2]
    assert rated("all", include_stubs=True) == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="every episode is a stub.*--include-stubs"):
        _page(root, tmp_path / "none", episode_ids=(1, 3))

    assert main(["export", "rating", str(root), "--out", str(tmp_path / "cli")]) == 0
    out, err = capsys.readouterr()
    assert "wrote 2 solver episodes" in out and "left out 2 stub episodes" in err and "--include-stubs" in err
    assert main(["export", "rating", str(root), "--out", str(tmp_path / "cli2"), "--include-stubs"]) == 0
    out, err = capsys.readouterr()
    assert "wrote 4 solver episodes" in out and "stub" not in err
