"""The .rrd export holds both views, chat, actions and the task-check timeline, readable by Rerun; its
header says "no prompt" for free play, and its map draws each avatar in its colour in the room."""

from dataclasses import replace
from pathlib import Path

import rerun.chunk

from recordings.codec import CodecConfig
from recordings.export_rrd import AVATAR_RGBA, export_rrd
from recordings.reader import SessionReader
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig
from sim.mjcf import AVATAR_RGB


def _export(tmp_path, num_steps: int, **header) -> Path:
    with SessionWriter(tmp_path / "s", "s0", WriterConfig(codec=CodecConfig("png"))) as session:
        start, steps, end = synthetic_episode("s0", 0, num_steps, seed=0)
        episode = session.start_episode(replace(start, **header))
        for step in steps:
            episode.add_step(step)
        episode.end(end)
    out = tmp_path / "episode.rrd"
    export_rrd(SessionReader(tmp_path / "s").episode(0), out)
    return out


def _column(path: Path, entity: str, column: str) -> list:
    for chunk in rerun.chunk.RrdReader(str(path)).stream():
        if chunk.entity_path == entity:
            return chunk.to_record_batch().column(column).to_pylist()
    raise AssertionError(f"{entity} is not in {path}")


def test_rrd_holds_views_chat_actions_and_task_checks(tmp_path):
    out = _export(tmp_path, 20)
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


def test_the_header_says_no_prompt_for_free_play(tmp_path):
    ((text,),) = _column(_export(tmp_path / "a", 3, prompt="", modifier=""), "/episode", "TextDocument:text")
    assert "- prompt: no prompt\n" in text and "****" not in text
    ((text,),) = _column(
        _export(tmp_path / "b", 3, prompt="Ask for a duck."), "/episode", "TextDocument:text"
    )
    assert "- prompt: **Ask for a duck.** yellow duck\n" in text


def test_the_map_draws_the_blue_setter_and_the_orange_solver_as_in_the_room(tmp_path):
    for role, rgba in AVATAR_RGBA.items():  # docs/sim.md: "A blue setter and an orange solver"
        assert rgba == (*(round(255 * c) for c in AVATAR_RGB[role]), 255), role
    setter, solver = AVATAR_RGBA["setter"], AVATAR_RGBA["solver"]
    assert setter[2] > setter[0] and solver[0] > solver[2]  # blue, orange
    colours = _column(_export(tmp_path, 3), "/world/avatars", "Points3D:colors")
    packed = [int.from_bytes(bytes(AVATAR_RGBA[role]), "big") for role in ("setter", "solver")]
    assert colours == [packed] * 3
