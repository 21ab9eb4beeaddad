"""`playroom rate serve`'s HTTP side: it serves the batch, stores good ratings, and answers hostile input with
a 400 naming the field while the data and the server survive."""

import http.client
import json
import socket
import threading

import pytest
from rating_testlib import write_session

from recordings.rate_server import MAX_BODY_BYTES, RatingServer
from recordings.rating_export import RatingExportConfig, export_rating_page
from recordings.reader import SessionReader


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    root = tmp_path_factory.mktemp("serve")
    session = write_session(root / "s0", "s0", (12, 10))
    export_rating_page(list(SessionReader(session)), root / "batch", RatingExportConfig(), str(session))
    server = RatingServer(session, root / "batch", port=0)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server, session
    server.shutdown()
    thread.join(timeout=10)


def _request(server, method, path, body=None, headers=None):
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
    base = {"Host": f"127.0.0.1:{server.port}"}
    if body is not None:
        base |= {"Content-Type": "application/json", "Content-Length": str(len(body))}
    connection.request(method, path, body=body, headers=base | (headers or {}))
    response = connection.getresponse()
    data = response.read()
    connection.close()
    return response.status, data


def _post(server, document, **headers):
    status, data = _request(server, "POST", "/ratings", json.dumps(document).encode(), headers)
    return status, json.loads(data)


def _doc(**fields):
    rating = {
        "session_id": "s0",
        "episode_id": 0,
        "role": "solver",
        "success": True,
        "success_step": 4,
        "rater": "ann",
        "time_unix_s": 1.7e9,
    } | fields
    return {"format": "playroom-ratings", "format_version": 1, "ratings": [rating]}


def test_serves_the_page_and_its_frames_but_nothing_else(server):
    server, _ = server
    status, page = _request(server, "GET", "/")
    assert status == 200 and b"playroom-ratings" in page
    assert _request(server, "GET", "/frames/000000.png")[1][:8] == b"\x89PNG\r\n\x1a\n"
    assert _request(server, "GET", "/frames/")[0] == 404  # no listings
    assert _request(server, "GET", "/../../../../etc/passwd")[0] == 404


def test_stores_a_posted_rating_once(server):
    server, session = server
    assert _post(server, _doc(rater="once")) == (200, {"stored": 1, "duplicates": 0})
    assert _post(server, _doc(rater="once")) == (200, {"stored": 0, "duplicates": 1})
    assert [r.rater for r in SessionReader(session).episode(0).ratings].count("once") == 1


@pytest.mark.parametrize(
    ("document", "message"),
    [
        (_doc(success="true"), "ratings[0]: Rating.success: expected bool"),
        (_doc(success_step=10**30), "ratings[0].success_step: expected an episode step in 0..11"),
        (_doc(episode_id=99), "ratings[0].episode_id: 99 is not a readable finished episode"),
        (_doc(session_id="../s0"), "ratings[0].session_id: '../s0' is not a session under"),
        (_doc(role=None), "ratings[0]: Rating.role: expected str"),
        (_doc(rater="<script>" * 20), "ratings[0].rater: expected a rater id of 1..100 characters"),
        ({"format": "playroom-ratings", "format_version": 1, "ratings": "all"}, "ratings: expected a list"),
        ([1, 2], "document: expected a JSON object"),
    ],
)
def test_bad_ratings_get_a_400_naming_the_field(server, document, message):
    server, session = server
    before = len(SessionReader(session).ratings())
    status, reply = _post(server, document)
    assert status == 400 and reply["error"].startswith(message), reply
    assert len(SessionReader(session).ratings()) == before


def test_hostile_requests_are_refused_and_the_server_carries_on(server):
    server, session = server
    body = json.dumps(_doc()).encode()
    assert _request(server, "POST", "/ratings", b"\xff\xfe{")[0] == 400
    status, data = _request(server, "POST", "/ratings", b"[" * 200_000)
    assert status == 400 and b"body: " in data
    assert _request(server, "POST", "/ratings", b'{"ratings": ')[0] == 400
    assert _request(server, "POST", "/ratings", body, {"Content-Type": "text/plain"})[0] == 415
    assert _request(server, "POST", "/ratings", body, {"Host": "evil.example:80"})[0] == 403
    assert _request(server, "GET", "/", headers={"Host": "attacker.test"})[0] == 403
    assert _request(server, "POST", "/ratings", body, {"Origin": "http://evil.example"})[0] == 403
    assert _request(server, "POST", "/other", body)[0] == 404
    assert _request(server, "PUT", "/ratings", body)[0] == 501
    status, data = _request(server, "POST", "/ratings", body, {"Content-Length": str(MAX_BODY_BYTES + 1)})
    assert status == 413 and b"Content-Length: at most" in data
    # A client that promises more than it sends is dropped without a store.
    with socket.create_connection(("127.0.0.1", server.port), timeout=30) as raw:
        raw.sendall(
            f"POST /ratings HTTP/1.1\r\nHost: 127.0.0.1:{server.port}\r\nContent-Type: application/json\r\n"
            f"Content-Length: 500\r\n\r\n{{".encode()
        )
        raw.shutdown(socket.SHUT_WR)
        assert raw.recv(4096).split(b"\r\n")[0].split()[1] == b"400"
    assert _post(server, _doc(rater="after")) == (200, {"stored": 1, "duplicates": 0})
    assert "after" in [r.rater for r in SessionReader(session).ratings()]


def test_listens_on_loopback_only(server):
    server, _ = server
    assert server.httpd.server_address[0] == "127.0.0.1"
