"""Helpers for live-session tests: a real `playroom serve` child process on a free loopback port."""

from __future__ import annotations

import contextlib
import signal
import socket
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    """Returns a loopback TCP port that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def running_server(
    record_dir: Path, *extra: str, server_id: str = "tst", grace_s: float = 1.0, endpoint: str = ""
):
    """Yields (process, endpoint) of a server recording into `record_dir`; stops it (SIGTERM) after."""
    endpoint = endpoint or f"tcp/127.0.0.1:{free_port()}"
    record_dir.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "playroom_cli.main", "serve", "--listen", endpoint]
    command += ["--record", str(record_dir), "--server-id", server_id, "--grace", str(grace_s)]
    # The scripted solver unless a test names a policy: tests must not depend on the bundled checkpoint.
    command += [*(() if "--policy" in extra else ("--policy", "scripted")), *extra]
    log = open(record_dir / "server.log", "ab")
    process = subprocess.Popen(
        command, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL
    )
    try:
        yield process, endpoint
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
            try:
                process.wait(60)  # stopping saves every open episode; a loaded CI machine is slow
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        log.close()


def server_log(record_dir: Path) -> str:
    """Returns what the server printed (for assertion messages)."""
    path = record_dir / "server.log"
    if not path.exists():
        return ""
    # The fuzz tests log every refused request; keep the lines that say something else.
    lines = [line for line in path.read_text(errors="replace").splitlines() if "refused" not in line]
    return "\n".join(lines[-60:])
