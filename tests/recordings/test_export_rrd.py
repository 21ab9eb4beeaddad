"""The .rrd export holds both views, chat, actions and the task-check timeline, readable by Rerun."""

import rerun.chunk

from recordings.codec import CodecConfig
from recordings.export_rrd import export_rrd
from recordings.reader import SessionReader
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig


def test_rrd_holds_views_chat_actions_and_task_checks(tmp_path):
    with SessionWriter(tmp_path / "s", "s0", WriterConfig(codec=CodecConfig("png"))) as session:
        start, steps, end = synthetic_episode("s0", 0, 20, seed=0)
        episode = session.start_episode(start)
        for step in steps:
            episode.add_step(step)
        episode.end(end)
    out = tmp_path / "episode.rrd"
    export_rrd(SessionReader(tmp_path / "s").episode(0), out)
    reader = rerun.chunk.RrdReader(str(out))
    (entry,) = reader.recordings()
    assert entry.application_id == "playroom" and entry.recording_id == "s0-episode-000000"
    rows: dict[str, int] = {}
    for chunk in reader.stream():
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    for entity in ("/views/setter", "/views/solver", "/world/avatars", "/actions/solver/move"):
        assert rows[entity] == 20, entity
    assert rows["/chat"] == 2  # "lift the yellow duck" and "ok"
    assert rows["/task_check"] == 3  # pending, success, and the human verdict
    assert rows["/episode"] == 1
