"""The writer's encoder process: encodes chunk frames and writes chunk files, off the recorder's GIL.

PyAV holds the GIL while libx264 encodes, so encoding on a thread would stall the simulator's step loop;
a child process does not. The parent sends, per chunk, two length-prefixed frames on stdin (a JSON control
object, then the chunk's Arrow IPC stream with raw frames) and reads one JSON line back. No pickle.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import struct
import sys
from pathlib import Path
from typing import BinaryIO

import pyarrow as pa

from recordings.chunks import encode_chunk_table
from recordings.codec import CodecConfig
from recordings.protocol import EpisodeStart, from_json_dict

_LENGTH = struct.Struct("<Q")


def write_frame(stream: BinaryIO, payload: bytes) -> None:
    """Writes one length-prefixed frame."""
    stream.write(_LENGTH.pack(len(payload)))
    stream.write(payload)


def read_frame(stream: BinaryIO) -> bytes | None:
    """Returns the next length-prefixed frame, or None at end of stream."""
    head = stream.read(_LENGTH.size)
    if len(head) < _LENGTH.size:
        return None
    (length,) = _LENGTH.unpack(head)
    payload = stream.read(length)
    return payload if len(payload) == length else None


def _die_with_parent(parent_pid: int) -> None:
    # A SIGKILLed recorder takes its encoder along (Linux), so no orphan writes into a directory that
    # `repair` may be finishing; elsewhere the orphan exits at end of stdin after its current chunk.
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent_pid:
        sys.exit(0)


def main(parent_pid: int) -> None:
    """Serves chunk jobs until stdin closes."""
    import av  # noqa: F401 - imported now, so the first chunk does not wait for it

    _die_with_parent(parent_pid)
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    stdout.write(b"ready\n")
    stdout.flush()
    while (control_bytes := read_frame(stdin)) is not None:
        table_bytes = read_frame(stdin)
        if table_bytes is None:
            return
        try:
            control = json.loads(control_bytes)
            start = from_json_dict(EpisodeStart, control["start"])
            table = pa.ipc.open_stream(pa.BufferReader(table_bytes)).read_all()
            record = encode_chunk_table(
                Path(control["dir"]), control["index"], start, table, CodecConfig(**control["codec"])
            )
            reply = {"ok": record}
        except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises it
            reply = {"error": f"{type(exc).__name__}: {exc}"}
        stdout.write(json.dumps(reply).encode() + b"\n")
        stdout.flush()


if __name__ == "__main__":
    main(int(sys.argv[1]))
