"""The framing and the JSON walk that Playroom's two wire formats share (`recordings.protocol`, whose messages
a recording stores, and `recordings.live`, the live-session control and viewer messages).

A framed message, all integers little-endian:

    offset  size  field
    0       4     magic (b"PLRM" protocol, b"PLRL" live)
    4       2     format version, uint16
    6       1     message kind, uint8
    7       1     reserved, 0
    8       4     JSON length L, uint32
    12      L     UTF-8 JSON describing the message
    12+L    ...   the payload bytes the JSON refers to (typed arrays, byte blobs)

Decoding builds dataclasses from JSON scalars only (no pickle) and raises `ProtocolError` naming the field.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import struct
import types
import typing
from typing import Any, get_type_hints

HEADER = struct.Struct("<4sHBBI")
"""magic, version, kind, reserved, JSON length."""


class ProtocolError(ValueError):
    """A message or its bytes do not follow the protocol; the text names the field and what is allowed."""


def fail(path: str, problem: str) -> typing.NoReturn:
    raise ProtocolError(f"{path}: {problem}")


def check(path: str, ok: bool, allowed: str, value: Any) -> None:
    if not ok:
        fail(path, f"expected {allowed}, got {value!r:.80}")


def frame(magic: bytes, version: int, kind: int, text: bytes, payload: list[bytes]) -> bytes:
    """Returns the framed message: header, the JSON `text`, then the payload parts back to back."""
    return b"".join([HEADER.pack(magic, version, kind, 0, len(text)), text, *payload])


def unframe(data: memoryview, magic: bytes, version: int, kinds: int, what: str) -> tuple[int, object, int]:
    """Returns (kind index, parsed JSON, offset after the JSON) of a framed message; ProtocolError if bad.

    The framing `recordings.protocol` and `recordings.live` share: magic, uint16 version, uint8 kind,
    reserved byte, uint32 JSON length, JSON, then the payload bytes the JSON describes.
    """
    if len(data) < HEADER.size:
        fail("header", f"expected at least {HEADER.size} bytes, got {len(data)}")
    got_magic, got_version, kind, _, json_len = HEADER.unpack_from(data)
    if got_magic != magic:
        fail("header.magic", f"expected {magic!r}, got {bytes(got_magic)!r}: not a Playroom {what} message")
    if got_version != version:
        fail(
            "header.version",
            f"this build reads {what} version {version}, got {got_version}; upgrade the older side",
        )
    if kind >= kinds:
        fail("header.kind", f"expected 0..{kinds - 1}, got {kind}")
    body_start = HEADER.size + json_len
    if body_start > len(data):
        fail(
            "header.json_length",
            f"{json_len} bytes of JSON declared but only {len(data) - HEADER.size} follow",
        )
    try:
        doc = json.loads(bytes(data[HEADER.size : body_start]))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:  # deep nesting is bad input too
        fail("json", f"expected UTF-8 JSON ({type(exc).__name__}: {exc})")
    return kind, doc, body_start


@functools.cache
def fields_of(cls: type) -> tuple[dict[str, Any], frozenset[str]]:
    """Returns (resolved type hints, field names) of a message dataclass (cached)."""
    return get_type_hints(cls), frozenset(f.name for f in dataclasses.fields(cls))


NOT_A_LEAF = object()
"""What a `value_from_json` leaf handler returns for a type it does not handle."""


def value_from_json(hint: Any, value: Any, path: str, leaf, max_items: int | None = None) -> Any:
    """Returns `value` (parsed JSON) as the type `hint` describes; ProtocolError names the bad field.

    Walks unions with None, message dataclasses, dicts and tuples, and checks int/str/bool exactly;
    `leaf(hint, value, path)` decodes what the framing carries outside the JSON (arrays, blobs) and
    numbers, or returns NOT_A_LEAF. Shared by `recordings.protocol` and `recordings.live`.
    """
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(hint)
        if value is None and type(None) in options:
            return None
        (inner,) = [o for o in options if o is not type(None)]
        return value_from_json(inner, value, path, leaf, max_items)
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            fail(path, f"expected an object, got {type(value).__name__}")
        hints, names = fields_of(hint)
        if set(value) != names:
            fail(path, f"expected fields {sorted(names)}, got {sorted(value)[:20]}")
        return hint(
            **{k: value_from_json(hints[k], v, f"{path}.{k}", leaf, max_items) for k, v in value.items()}
        )
    decoded = leaf(hint, value, path)
    if decoded is not NOT_A_LEAF:
        return decoded
    if origin is dict:
        _, inner = typing.get_args(hint)
        if not isinstance(value, dict):
            fail(path, f"expected an object, got {type(value).__name__}")
        return {k: value_from_json(inner, v, f"{path}[{k!r}]", leaf, max_items) for k, v in value.items()}
    if origin is tuple:
        inner = typing.get_args(hint)[0]
        if not isinstance(value, list) or (max_items is not None and len(value) > max_items):
            limit = "" if max_items is None else f" (at most {max_items} items)"
            fail(path, f"expected a list{limit}, got {type(value).__name__}")
        return tuple(value_from_json(inner, v, f"{path}[{i}]", leaf, max_items) for i, v in enumerate(value))
    if hint in (int, str, bool) and type(value) is not hint:
        fail(path, f"expected {hint.__name__}, got {value!r:.60}")
    return value
