"""Chunk files: an episode's steps as an Arrow table whose frames are encoded, written durably.

Used in the recorder's process (`recordings.writer`) and in its encoder process
(`recordings.encoder_process`), which is why it is neither of them.
"""

from __future__ import annotations

import hashlib
import io
from pathlib import Path

import numpy as np
import pyarrow as pa

from recordings import schema
from recordings.codec import ChunkEncoder, CodecConfig
from recordings.protocol import EpisodeStart, Step


def codec_to_json(config: CodecConfig) -> dict:
    """Returns the codec settings stored in episode headers."""
    return {"name": config.name, "crf": config.crf, "preset": config.preset, "png_level": config.png_level}


def raw_chunk_table(start: EpisodeStart, steps: list[Step]) -> pa.Table:
    """Returns the chunk table of `steps` with raw (unencoded) frames: H*W*3 RGB bytes per row."""
    raw = {camera: [s.frames[camera].tobytes() for s in steps] for camera in start.cameras}
    return schema.steps_to_table(start, steps, raw)


def encode_chunk_table(
    partial_dir: Path, index: int, start: EpisodeStart, raw: pa.Table, codec: CodecConfig
) -> dict:
    """Encodes the raw frames of a chunk table and writes the chunk durably; returns its header entry."""
    table = raw
    shape = (start.frame_height, start.frame_width, 3)
    for camera in start.cameras:
        encoder = ChunkEncoder(codec, *shape[:2])
        name = f"frame.{camera}"
        packets = [
            encoder.encode(np.frombuffer(b, np.uint8).reshape(shape)) for b in raw.column(name).to_pylist()
        ]
        position = table.schema.get_field_index(name)
        table = table.set_column(position, table.schema.field(name), pa.array(packets, pa.binary()))
    sink = io.BytesIO()
    with pa.ipc.new_file(sink, table.schema) as arrow_writer:
        arrow_writer.write_table(table)
    data = sink.getvalue()
    chunk_name = schema.chunk_file_name(index)
    schema.write_atomic(partial_dir / chunk_name, data)
    return {
        "file": chunk_name,
        "first_step": int(raw.column("step")[0].as_py()),
        "num_steps": raw.num_rows,
        "sha256": hashlib.sha256(data).hexdigest(),
    }


def write_chunk(
    partial_dir: Path, index: int, start: EpisodeStart, steps: list[Step], codec: CodecConfig
) -> dict:
    """Encodes and durably writes one chunk in this process; returns its entry for the episode header."""
    return encode_chunk_table(partial_dir, index, start, raw_chunk_table(start, steps), codec)
