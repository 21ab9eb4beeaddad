"""Ratings documents: validation naming the field, locked idempotent storage, the reader, `playroom import ratings`."""

import json
import threading

import pytest
from rating_testlib import write_session

from playroom_cli.main import main
from recordings import protocol, schema
from recordings.rating_import import SessionIndex, import_ratings
from recordings.ratings import RatingError, add_ratings, parse_ratings_document, ratings_document
from recordings.reader import SessionReader
from recordings.writer import SessionWriter


def _rating(**fields):
    record = {
        "session_id": "s0",
        "episode_id": 1,
        "role": "solver",
        "success": True,
        "success_step": 7,
        "rater": "ann",
        "time_unix_s": 1.7e9,
    }
    return record | fields


def _doc(*ratings):
    return {
        "format": "playroom-ratings",
        "format_version": 1,
        "batch_id": "b",
        "source_dir": "",
        "ratings": list(ratings),
    }


@pytest.fixture
def session(tmp_path):
    return write_session(tmp_path / "s0", "s0", (12, 10))


@pytest.mark.parametrize(
    ("record", "message"),
    [
        (_rating(success="yes"), r"ratings\[0\]: Rating.success: expected bool"),
        (_rating(episode_id=1.5), r"ratings\[0\]: Rating.episode_id: expected int"),
        (_rating(episode_id=True), r"Rating.episode_id: expected int"),
        (_rating(episode_id=-1), r"ratings\[0\].episode_id: expected an int >= 0"),
        (_rating(role="referee"), r"Rating.role: expected one of \('setter', 'solver'\)"),
        (_rating(rater=""), r"ratings\[0\].rater: expected a rater id of 1..100"),
        (_rating(rater="x" * 101), r"ratings\[0\].rater: expected a rater id"),
        (_rating(rater="a\nb"), r"ratings\[0\].rater: control characters"),
        (_rating(time_unix_s=float("nan")), r"ratings\[0\].time_unix_s"),
        (_rating(time_unix_s="now"), r"Rating.time_unix_s: expected a number"),
        (
            _rating(success=False, success_step=3),
            r"ratings\[0\].success_step: must be null when success is false",
        ),
        (_rating(session_id=""), r"ratings\[0\].session_id: expected the session id"),
        (_rating(extra=1), r"ratings\[0\]: Rating: expected fields"),
        ({k: v for k, v in _rating().items() if k != "rater"}, r"Rating: expected fields"),
        ("not an object", r"ratings\[0\]: Rating: expected an object"),
    ],
)
def test_each_bad_field_is_named(record, message):
    with pytest.raises(RatingError, match=message):
        parse_ratings_document(_doc(record))


def test_document_level_errors_are_named():
    with pytest.raises(RatingError, match="document: expected a JSON object"):
        parse_ratings_document([])
    with pytest.raises(RatingError, match="format: expected 'playroom-ratings'"):
        parse_ratings_document(_doc() | {"format": "x"})
    with pytest.raises(RatingError, match="format_version: this build reads 1"):
        parse_ratings_document(_doc() | {"format_version": 2})
    with pytest.raises(RatingError, match="ratings: expected a list"):
        parse_ratings_document(_doc() | {"ratings": {}})
    with pytest.raises(RatingError, match="ratings: at most 10000"):
        parse_ratings_document(_doc(*[_rating()] * 10_001))


def test_index_checks_session_episode_and_step_before_writing_anything(session):
    index = SessionIndex(session.parent)
    good = parse_ratings_document(_doc(_rating()))[0]
    for bad, message in (
        (_rating(session_id="s9"), r"ratings\[1\].session_id: 's9' is not a session under"),
        (_rating(episode_id=5), r"ratings\[1\].episode_id: 5 is not a readable finished episode"),
        (_rating(success_step=10), r"ratings\[1\].success_step: expected an episode step in 0..9, got 10"),
    ):
        with pytest.raises(RatingError, match=message):
            index.store([good] + parse_ratings_document(_doc(bad)))
    assert SessionReader(session).ratings() == []  # the good rating was not stored either


def test_store_is_idempotent_and_the_reader_sees_every_field(session):
    ratings = parse_ratings_document(_doc(_rating(), _rating(rater="bo", success=False, success_step=None)))
    index = SessionIndex(session)
    assert index.store(ratings) == (2, 0)
    assert index.store(ratings) == (0, 2)
    got = SessionReader(session).episode(1).ratings
    assert [protocol.to_json_dict(r) for r in got] == [protocol.to_json_dict(r) for r in ratings]
    assert SessionReader(session).episode(0).ratings == []


def test_concurrent_writers_lose_nothing(session):
    directory = session / schema.episode_dir_name(0)

    def rate(worker):
        for i in range(10):
            add_ratings(directory, [protocol.Rating(0, f"w{worker}", True, i, 1.7e9 + i, "solver", "s0")])

    threads = [threading.Thread(target=rate, args=(w,)) for w in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(SessionReader(session).episode(0).ratings) == 40


def test_writer_add_rating_fills_the_session_and_a_legacy_file_reads_as_solver(session):
    with SessionWriter(session, "s0") as writer:
        writer.add_rating(protocol.Rating(0, "cy", False, None, 1.7e9, "setter"))
        with pytest.raises(protocol.ProtocolError, match="Rating.session_id: expected 's0'"):
            writer.add_rating(protocol.Rating(0, "cy", False, None, 1.7e9, "setter", "other"))
    (rating,) = SessionReader(session).episode(0).ratings
    assert (rating.session_id, rating.role, rating.rater) == ("s0", "setter", "cy")
    legacy = {"episode_id": 1, "rater": "old", "success": True, "success_step": 2, "time_unix_s": 1.0}
    schema.write_atomic(session / "episode-000001" / schema.RATINGS, schema.dump_json({"ratings": [legacy]}))
    (rating,) = SessionReader(session).episode(1).ratings
    assert (rating.session_id, rating.role, rating.success_step) == ("s0", "solver", 2)


def test_import_cli_uses_the_source_dir_and_is_safe_to_repeat(session, tmp_path, capsys):
    path = tmp_path / "ratings.json"
    ratings = parse_ratings_document(_doc(_rating(), _rating(episode_id=0, success_step=3)))
    path.write_text(json.dumps(ratings_document(ratings, "b", str(session))))
    assert main(["import", "ratings", str(path)]) == 0
    assert "stored 2 ratings" in capsys.readouterr().out
    assert main(["import", "ratings", str(path), "--into", str(session.parent)]) == 0
    out = capsys.readouterr().out
    assert "stored 0 ratings" in out and "(2 were already there)" in out
    assert len(SessionReader(session).ratings()) == 2


def test_import_cli_rejects_bad_files_and_imports_nothing(session, tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_doc(_rating(), _rating(success="maybe")) | {"source_dir": str(session)}))
    assert main(["import", "ratings", str(path)]) == 1
    assert "ratings[1]: Rating.success: expected bool" in capsys.readouterr().err
    path.write_text("[" * 100_000)
    assert main(["import", "ratings", str(path), "--into", str(session)]) == 1
    assert "not a readable JSON file" in capsys.readouterr().err
    path.write_text(json.dumps(_doc(_rating())))
    assert main(["import", "ratings", str(path)]) == 2
    assert "pass --into DIR" in capsys.readouterr().err
    assert SessionReader(session).ratings() == []


def test_import_into_the_wrong_recordings_names_the_session(session, tmp_path, capsys):
    other = write_session(tmp_path / "s1", "s1", (5,))
    path = tmp_path / "r.json"
    path.write_text(json.dumps(_doc(_rating())))
    with pytest.raises(RatingError, match="session_id: 's0' is not a session under"):
        import_ratings(json.loads(path.read_text()), other)
