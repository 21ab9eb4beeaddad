"""`playroom play` in a pseudo-terminal, as a person runs it: start it, read what it prints, type lines."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_ESCAPES = re.compile(r"\x1b(\[[0-9;?]*[ -/]*[@-~]|\][^\x07]*\x07|[()][A-Z0-9]|[=>])")


class PlayInPty:
    """A `playroom play` child on a 200x40 pty; `expect` waits for text in what it printed (escapes
    removed), `type` sends a line as typed keys."""

    def __init__(self, cwd: Path, *args: str) -> None:
        master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 200, 0, 0))
        env = {
            **os.environ,
            "HOME": str(cwd),
            "TERM": "xterm",
            "PYTHONUNBUFFERED": "1",
            "PROMPT_TOOLKIT_NO_CPR": "1",
        }
        command = [sys.executable, "-m", "playroom_cli.main", "play", *args]
        self.process = subprocess.Popen(
            command, cwd=cwd, stdin=slave, stdout=slave, stderr=slave, env=env, start_new_session=True
        )
        os.close(slave)
        self._fd, self.text = master, ""

    def _read(self, timeout_s: float) -> None:
        ready, _, _ = select.select([self._fd], [], [], timeout_s)
        if ready:
            try:
                data = os.read(self._fd, 65536)
            except OSError:  # the child closed the terminal
                data = b""
            self.text += _ESCAPES.sub("", data.decode("utf-8", "replace")).replace("\r", "")

    def expect(self, pattern: str, timeout_s: float = 60.0) -> re.Match:
        """Returns the first match of regex `pattern` in the output, waiting up to `timeout_s`."""
        deadline = time.monotonic() + timeout_s
        while True:
            found = re.search(pattern, self.text)
            if found:
                return found
            if time.monotonic() > deadline or self.process.poll() is not None and not self._pending():
                raise AssertionError(
                    f"no {pattern!r} within {timeout_s} s; the terminal showed:\n{self.text}"
                )
            self._read(0.2)

    def _pending(self) -> bool:
        return bool(select.select([self._fd], [], [], 0.1)[0])

    def type(self, line: str) -> None:
        os.write(self._fd, line.encode() + b"\r")

    def close(self, timeout_s: float = 60.0) -> int:
        """Waits for the child to exit (SIGTERM after `timeout_s`); returns its exit status."""
        try:
            return self.process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGTERM)
            return self.process.wait(30)
        finally:
            os.close(self._fd)
