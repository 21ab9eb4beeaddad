"""The checker names bad files; corrupt episodes are skipped by the reader; repair recovers partials."""

import json

import pytest

from recordings.check import check_numbering, check_session, episode_ids_on_disk, repair_session
from recordings.codec import CodecConfig
from recordings.reader import EpisodeReader, SessionReader
from recordings.schema import FormatError
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig

CONFIG = WriterConfig(chunk_steps=5, codec=CodecConfig("png"))


@pytest.fixture
def session(tmp_path):
    with SessionWriter(tmp_path, "s0", CONFIG) as writer:
        for e in range(3):
            start, steps, end = synthetic_episode("s0", e, 12, seed=e, nq=4, nv=3)
            episode = writer.start_episode(start)
            for step in steps:
                episode.add_step(step)
            episode.end(end)
    return tmp_path


def _only_problem(root, where):
    problems = check_session(root)
    assert len(problems) == 1, problems
    assert where in str(problems[0].path), problems
    return problems[0]


def test_a_clean_session_has_no_problems(session):
    assert check_session(session, decode_frames=True) == []


def test_flipped_byte_in_a_chunk_is_named_and_the_episode_skipped(session):
    chunk = session / "episode-000001" / "chunk-000001.arrow"
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0xFF
    chunk.write_bytes(bytes(data))
    problem = _only_problem(session, "episode-000001")
    assert "chunk-000001.arrow" in problem.message and "SHA-256" in problem.message
    reader = SessionReader(session)
    assert [e.start.episode_id for e in reader] == [0, 2]
    assert len(reader.problems) == 1 and "episode-000001" in str(reader.problems[0].path)


def test_truncated_chunk_is_reported(session):
    chunk = session / "episode-000002" / "chunk-000000.arrow"
    chunk.write_bytes(chunk.read_bytes()[:100])
    assert "chunk-000000.arrow" in _only_problem(session, "episode-000002").message


def test_wrong_episode_format_version_is_refused_with_a_fix(session):
    path = session / "episode-000000" / "episode.json"
    header = json.loads(path.read_text())
    header["format_version"] = 99
    path.write_text(json.dumps(header))
    assert "format_version" in _only_problem(session, "episode-000000").message
    with pytest.raises(FormatError, match="upgrade playroom"):
        EpisodeReader(session / "episode-000000")


def test_missing_chunk_and_count_mismatch_are_reported(session):
    (session / "episode-000000" / "chunk-000002.arrow").unlink()
    assert "chunk-000002.arrow" in _only_problem(session, "episode-000000").message


def test_frame_packet_that_does_not_decode_is_named(session, tmp_path):
    # Rewrite a chunk with a broken PNG but a matching checksum: only decoding finds it.
    import hashlib
    import io

    import pyarrow as pa

    directory = session / "episode-000001"
    chunk_path = directory / "chunk-000000.arrow"
    table = pa.ipc.open_file(chunk_path).read_all()
    packets = table.column("frame.solver").to_pylist()
    packets[2] = b"not a png"
    table = table.set_column(
        table.schema.get_field_index("frame.solver"),
        pa.field("frame.solver", pa.binary(), nullable=False),
        pa.array(packets, pa.binary()),
    )
    sink = io.BytesIO()
    with pa.ipc.new_file(sink, table.schema) as w:
        w.write_table(table)
    chunk_path.write_bytes(sink.getvalue())
    header_path = directory / "episode.json"
    header = json.loads(header_path.read_text())
    header["chunks"][0]["sha256"] = hashlib.sha256(sink.getvalue()).hexdigest()
    header_path.write_text(json.dumps(header))
    assert check_session(session) == []
    problems = check_session(session, decode_frames=True)
    assert len(problems) == 1 and "frame.solver" in problems[0].message and "frame 2" in problems[0].message


def test_index_gaps_and_unindexed_episodes_are_reported_and_repaired(session):
    index_path = session / "session.json"
    index = json.loads(index_path.read_text())
    index["episodes"] = index["episodes"][:1]
    index_path.write_text(json.dumps(index))
    messages = [p.message for p in check_session(session)]
    assert sum("missing from the index" in m for m in messages) == 2
    repair_session(session)
    assert check_session(session) == []


def test_gap_in_episode_ids_is_reported(session):
    (session / "episode-000001").rename(session / "elsewhere")
    messages = " ".join(p.message for p in check_session(session))
    assert "gaps: [1]" in messages and "listed in the index" in messages


def _write_session(root, session_id, episode_ids):
    with SessionWriter(root, session_id, CONFIG) as writer:
        for e in episode_ids:
            start, steps, end = synthetic_episode(session_id, e, 6, seed=e, nq=4, nv=3)
            episode = writer.start_episode(start)
            for step in steps:
                episode.add_step(step)
            episode.end(end)
    return root


def _numbering(*roots):
    return check_numbering({root: episode_ids_on_disk(root) for root in roots})


def test_a_run_numbered_across_sessions_passes_and_its_gaps_are_still_found(tmp_path):
    # As `playroom generate` writes a run: the second session goes on where the first stopped.
    first = _write_session(tmp_path / "session-0000", "session-0000", [0, 1, 2])
    second = _write_session(tmp_path / "session-0001", "session-0001", [3, 4, 5])
    assert check_session(first) == [] and check_session(second) == [] and _numbering(first, second) == []
    # A hole inside a session.
    (second / "episode-000004").rename(tmp_path / "elsewhere")
    repair_session(second)  # the index forgets it too: only the numbering tells
    assert [p.message for p in check_session(second)] == ["episode ids have gaps: [4] are absent"]
    # A session's first episode: only the sessions together tell.
    (second / "episode-000003").rename(tmp_path / "elsewhere-too")
    repair_session(second)
    assert check_session(second) == []
    (problem,) = _numbering(first, second)
    assert problem.path == tmp_path and "[3, 4] are absent" in problem.message


def test_sessions_numbered_each_from_zero_must_each_start_at_zero(tmp_path):
    a = _write_session(tmp_path / "a", "a", [0, 1])
    b = _write_session(tmp_path / "b", "b", [0, 1, 2])
    assert _numbering(a, b) == []
    (b / "episode-000000").rename(tmp_path / "elsewhere")
    repair_session(b)
    (problem,) = _numbering(a, b)
    assert problem.path == b and "start at 1" in problem.message and "[0]" in problem.message
    assert _numbering(b) == []  # alone, a session may be a later part of a run


def test_corrupt_index_is_reported_and_rebuilt(session):
    (session / "session.json").write_bytes(b"{not json")
    assert "not valid JSON" in _only_problem(session, "session.json").message
    assert len(list(SessionReader(session))) == 3
    repair_session(session)
    assert check_session(session) == []


def test_repair_finishes_a_partial_episode_and_sets_aside_a_corrupt_chunk(session):
    start, steps, _ = synthetic_episode("s0", 3, 17, seed=3, nq=4, nv=3)
    writer = SessionWriter(session, "s0", CONFIG)
    episode = writer.start_episode(start)
    for step in steps:
        episode.add_step(step)
    writer.close()  # no end(): as if the process died after 3 durable chunks, 2 steps unflushed
    partial = session / "episode-000003.partial"
    (partial / "chunk-000003.arrow.tmp").write_bytes(b"half a chunk")
    (partial / "chunk-000002.arrow").write_bytes(b"garbage")
    assert any("unfinished" in p.message for p in check_session(session))
    report = repair_session(session)
    assert report.finished == [3] and report.steps_recovered == {3: 10}
    assert [p.name for p in report.set_aside] == ["chunk-000002.arrow.corrupt"]
    assert check_session(session) == []
    repaired = SessionReader(session).episode(3)
    assert repaired.repaired and repaired.end.reason == "crashed" and len(repaired) == 10


def test_start_header_not_yet_durable_leaves_nothing_to_keep(session):
    partial = session / "episode-000003.partial"
    partial.mkdir()
    (partial / "start.json.tmp").write_bytes(b"{")
    repair_session(session)
    assert not partial.exists() and check_session(session) == []


def test_unknown_protocol_version_in_a_header_is_refused(session):
    path = session / "episode-000002" / "episode.json"
    header = json.loads(path.read_text())
    header["protocol_version"] = 7
    path.write_text(json.dumps(header))
    assert "protocol_version" in _only_problem(session, "episode-000002").message


def test_schema_mismatch_names_the_chunk(session):
    path = session / "episode-000000" / "episode.json"
    header = json.loads(path.read_text())
    header["start"]["nq"] = 5
    path.write_text(json.dumps(header))
    assert "schema differs" in _only_problem(session, "episode-000000").message


def test_a_step_without_a_frame_is_reported(session):
    import hashlib
    import io

    import pyarrow as pa

    directory = session / "episode-000002"
    chunk_path = directory / "chunk-000001.arrow"
    table = pa.ipc.open_file(chunk_path).read_all()
    packets = table.column("frame.setter").to_pylist()
    packets[0] = b""
    position = table.schema.get_field_index("frame.setter")
    table = table.set_column(position, table.schema.field(position), pa.array(packets, pa.binary()))
    sink = io.BytesIO()
    with pa.ipc.new_file(sink, table.schema) as w:
        w.write_table(table)
    chunk_path.write_bytes(sink.getvalue())
    header_path = directory / "episode.json"
    header = json.loads(header_path.read_text())
    header["chunks"][1]["sha256"] = hashlib.sha256(sink.getvalue()).hexdigest()
    header_path.write_text(json.dumps(header))
    message = _only_problem(session, "episode-000002").message
    assert "chunk-000001.arrow" in message and "frame count differs from step count" in message
