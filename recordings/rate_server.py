"""`playroom rate serve`: the rating page over HTTP on loopback, and ratings POSTed from it into the episodes.

Standard library only (`http.server`). It binds 127.0.0.1 and nothing else, answers only requests whose
Host is this loopback address (a DNS-rebinding page cannot reach it) and POSTs that are JSON and either
same-origin or without an Origin. Every posted rating is checked (`recordings.ratings`) before any is
written; a bad one gets a 400 whose `error` names the field, and the server carries on.
"""

from __future__ import annotations

import json
import sys
import threading
from http import HTTPStatus
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from recordings.rating_import import SessionIndex
from recordings.ratings import RatingError, parse_ratings_document

MAX_BODY_BYTES = 4 * 1024 * 1024
"""A full batch of ratings is tens of kilobytes; anything near this is not from the page."""
REQUEST_TIMEOUT_S = 10.0
"""A client that stops sending mid-request is dropped after this long (its thread is freed)."""
RATINGS_PATH = "/ratings"


class RatingServer:
    """Serves `batch_dir` and stores ratings POSTed to /ratings in the sessions under `recordings_dir`."""

    def __init__(self, recordings_dir: str | Path, batch_dir: str | Path, port: int = 0) -> None:
        self.index = SessionIndex(recordings_dir)
        self.batch_dir = Path(batch_dir)
        if not (self.batch_dir / "index.html").is_file():
            raise FileNotFoundError(
                f"{self.batch_dir}: no index.html; make one with `playroom export rating`"
            )
        self.store_lock = threading.Lock()
        self.httpd = ThreadingHTTPServer(("127.0.0.1", port), _handler_class(self))
        self.httpd.daemon_threads = True
        self.port: int = self.httpd.server_address[1]
        self.allowed_hosts = {f"127.0.0.1:{self.port}", f"localhost:{self.port}"}

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://127.0.0.1:{self.port}/"

    def serve_forever(self) -> None:
        """Handles requests until `shutdown()` (from another thread) or KeyboardInterrupt."""
        self.httpd.serve_forever()

    def shutdown(self) -> None:
        """Stops `serve_forever` and closes the socket."""
        self.httpd.shutdown()
        self.httpd.server_close()

    def store(self, body: bytes) -> dict[str, Any]:
        """Parses, checks and stores a ratings document; raises RatingError naming the bad field."""
        try:
            document = json.loads(body.decode("utf-8"))
        except UnicodeDecodeError as exc:
            raise RatingError(f"body: not UTF-8 ({exc.reason} at byte {exc.start})") from exc
        except RecursionError as exc:
            raise RatingError("body: JSON nested too deeply") from exc
        except json.JSONDecodeError as exc:
            raise RatingError(f"body: not JSON ({exc.msg} at line {exc.lineno} column {exc.colno})") from exc
        ratings = parse_ratings_document(document)
        with self.store_lock:
            stored, duplicates = self.index.store(ratings)
        return {"stored": stored, "duplicates": duplicates}


def _handler_class(server: RatingServer) -> type[SimpleHTTPRequestHandler]:
    class Handler(_Handler):
        rating_server = server

        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, directory=str(server.batch_dir), **kwargs)

    return Handler


class _Handler(SimpleHTTPRequestHandler):
    rating_server: RatingServer
    timeout = REQUEST_TIMEOUT_S
    server_version = "playroom-rate"
    sys_version = ""

    def _reply_json(self, status: HTTPStatus, value: dict[str, Any]) -> None:
        body = json.dumps(value).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _error(self, status: HTTPStatus, message: str) -> None:
        self.close_connection = True
        self._reply_json(status, {"error": message})

    def _host_ok(self) -> bool:
        host = self.headers.get("Host", "")
        if host in self.rating_server.allowed_hosts:
            return True
        self._error(
            HTTPStatus.FORBIDDEN,
            f"Host: expected one of {sorted(self.rating_server.allowed_hosts)}, got {host[:80]!r}",
        )
        return False

    def do_GET(self) -> None:  # noqa: N802 - http.server's naming
        if self._host_ok():
            super().do_GET()

    def do_HEAD(self) -> None:  # noqa: N802
        if self._host_ok():
            super().do_HEAD()

    def list_directory(self, path: str) -> None:
        self.send_error(HTTPStatus.NOT_FOUND, "no directory listings")
        return None

    def do_POST(self) -> None:  # noqa: N802
        if not self._host_ok():
            return
        if self.path.split("?", 1)[0] != RATINGS_PATH:
            self._error(HTTPStatus.NOT_FOUND, f"path: POST ratings to {RATINGS_PATH}, got {self.path[:80]!r}")
            return
        origin = self.headers.get("Origin")
        allowed_origins = {f"http://{host}" for host in self.rating_server.allowed_hosts}
        if origin is not None and origin not in allowed_origins:
            self._error(HTTPStatus.FORBIDDEN, f"Origin: only this page may post ratings, got {origin[:80]!r}")
            return
        content_type = self.headers.get("Content-Type", "")
        if content_type.split(";", 1)[0].strip().lower() != "application/json":
            self._error(
                HTTPStatus.UNSUPPORTED_MEDIA_TYPE,
                f"Content-Type: expected application/json, got {content_type[:80]!r}",
            )
            return
        length_text = self.headers.get("Content-Length")
        if length_text is None or not length_text.isdigit():
            self._error(
                HTTPStatus.LENGTH_REQUIRED, f"Content-Length: expected a byte count, got {length_text!r:.40}"
            )
            return
        length = int(length_text)
        if length > MAX_BODY_BYTES:
            self._error(
                HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                f"Content-Length: at most {MAX_BODY_BYTES} bytes, got {length}",
            )
            return
        try:
            body = self.rfile.read(length)
        except TimeoutError:
            self._error(HTTPStatus.REQUEST_TIMEOUT, f"body: not received within {REQUEST_TIMEOUT_S} s")
            return
        if len(body) != length:
            self._error(HTTPStatus.BAD_REQUEST, f"body: {len(body)} bytes, Content-Length said {length}")
            return
        try:
            reply = self.rating_server.store(body)
        except RatingError as exc:
            self._error(HTTPStatus.BAD_REQUEST, str(exc))
            return
        except OSError as exc:  # a full disk: nothing half-written (atomic replace), say so
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"storing failed, nothing half-written: {exc}")
            return
        self.log_message("stored %d ratings (%d duplicates)", reply["stored"], reply["duplicates"])
        self._reply_json(HTTPStatus.OK, reply)

    def log_request(self, code: int | str = "-", size: int | str = "-") -> None:
        # Frames are many GETs; log only what a person running the server wants to see.
        if self.command == "POST" or (isinstance(code, int) and code >= 400):
            super().log_request(code, size)

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - http.server's signature
        sys.stderr.write(f"{self.address_string()} {format % args}\n")
