"""The `playroom serve` child process that `playroom play` (without `--connect`) and `playroom bench viewer`
start on a free loopback port, and stop with SIGTERM so the server saves the open episode. Stdlib only.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
from pathlib import Path


def free_port() -> int:
    """Returns a TCP port on loopback that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(
    policy: str, record: str, log_path: Path, extra: tuple[str, ...] = ()
) -> tuple[subprocess.Popen, str]:
    """Starts `playroom serve` on a free loopback port; returns the process and its endpoint."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    log_path.parent.mkdir(parents=True, exist_ok=True)
    command = [sys.executable, "-m", "playroom_cli.main", "serve", "--listen", endpoint, "--policy", policy]
    command += ["--record", record, "--max-sessions", "2", *extra]
    with open(log_path, "ab") as log:
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    return process, endpoint


def stop_server(process: subprocess.Popen, timeout_s: float = 20.0) -> int:
    """Stops the embedded server (SIGTERM, so it saves the open episode); returns its exit status."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            return process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
    return process.wait()
