"""The one codec of Playroom's two wire formats: `recordings.protocol` (the messages a recording stores) and
`recordings.live` (the live-session control and viewer messages) each hold their messages and one `Codec`.

A framed message, all integers little-endian:

    offset  size  field
    0       4     magic (b"PLRM" protocol, b"PLRL" live)
    4       2     format version, uint16
    6       1     message kind, uint8 (index into the format's kinds; append only)
    7       1     reserved, 0
    8       4     JSON length L, uint32
    12      L     UTF-8 JSON: {"fields": {...}, "<listing>": [...]}
    12+L    ...   the payload bytes the listing describes, back to back

What travels outside the JSON is the format's `Payload`: typed arrays ("arrays", `ArrayPayload`) in the
protocol, byte blobs ("blobs", `BlobPayload`) in the live format; inside "fields" such a value is a
reference, {"$array": i} or {"$blob": i}. Decoding builds dataclasses from JSON scalars and the payload
only (no pickle) and raises `ProtocolError` naming the field.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import struct
import types
import typing
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, get_type_hints

import numpy as np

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


Leaf = Callable[[Any, Any, str], Any]
"""`leaf(hint, value, path)`: the decoded value of a field of type `hint`, or NOT_A_LEAF."""


class Payload:
    """What a wire format carries outside its JSON, how the JSON lists it and how "fields" refer to it."""

    listing_key: str
    """The key of the JSON document that lists the payload ("arrays", "blobs")."""
    hint: type
    """The field type whose values travel in the payload."""

    def takes(self, value: Any) -> bool:
        """Returns whether `value` (a field value being encoded) travels in the payload."""
        raise NotImplementedError

    def keep(self, value: Any) -> Any:
        """Returns the item the payload stores for `value`."""
        raise NotImplementedError

    def listing(self, items: list) -> list:
        """Returns the JSON list that describes `items`, in order."""
        raise NotImplementedError

    def parts(self, items: list) -> list[bytes]:
        """Returns the bytes that follow the JSON, one part per item."""
        raise NotImplementedError

    def read(self, listing: list, data: memoryview, body_start: int) -> list:
        """Returns the items `listing` describes in the bytes after `body_start`; ProtocolError if bad."""
        raise NotImplementedError

    def reference(self, index: int) -> dict:
        """Returns how "fields" refer to item `index`."""
        raise NotImplementedError

    def resolve(self, value: Any, items: list, path: str) -> Any:
        """Returns the item a reference in "fields" names; ProtocolError naming `path` if it names none."""
        raise NotImplementedError


class ArrayPayload(Payload):
    """Typed arrays: listed as {"dtype", "shape", "offset"}, each array's little-endian C-order bytes."""

    listing_key = "arrays"
    hint = np.ndarray
    DTYPES = ("|u1", "|i1", "<i2", "<i4", "<i8", "<f4", "<f8", "|b1")
    """The dtypes a listing may name."""

    def takes(self, value: Any) -> bool:
        return isinstance(value, np.ndarray)

    def keep(self, value: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(value).astype(value.dtype.newbyteorder("<"), copy=False)

    def listing(self, items: list) -> list:
        specs, offset = [], 0
        for a in items:
            specs.append({"dtype": a.dtype.str, "shape": list(a.shape), "offset": offset})
            offset += a.nbytes
        return specs

    def parts(self, items: list) -> list[bytes]:
        return [a.tobytes() for a in items]

    def read(self, listing: list, data: memoryview, body_start: int) -> list:
        payload = data[body_start:]
        return [self._array(f"arrays[{i}]", spec, payload) for i, spec in enumerate(listing)]

    def _array(self, path: str, spec: Any, payload: memoryview) -> np.ndarray:
        if not isinstance(spec, dict) or set(spec) != {"dtype", "shape", "offset"}:
            fail(path, 'expected {"dtype", "shape", "offset"}')
        dtype_str, shape, offset = spec["dtype"], spec["shape"], spec["offset"]
        if dtype_str not in self.DTYPES:
            fail(f"{path}.dtype", f"expected one of {self.DTYPES}, got {dtype_str!r}")
        if not (isinstance(shape, list) and all(isinstance(s, int) and s >= 0 for s in shape)):
            fail(f"{path}.shape", f"expected a list of ints >= 0, got {shape!r}")
        dtype = np.dtype(dtype_str)
        nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
        if not isinstance(offset, int) or offset < 0 or offset + nbytes > len(payload):
            fail(
                f"{path}.offset",
                f"{nbytes} bytes at offset {offset!r} lie outside the {len(payload)}-byte payload",
            )
        return np.frombuffer(payload, dtype, count=nbytes // dtype.itemsize, offset=offset).reshape(shape)

    def reference(self, index: int) -> dict:
        return {"$array": index}

    def resolve(self, value: Any, items: list, path: str) -> np.ndarray:
        if not (
            isinstance(value, dict)
            and set(value) == {"$array"}
            and isinstance(value["$array"], int)
            and 0 <= value["$array"] < len(items)
        ):
            fail(path, f'expected {{"$array": index < {len(items)}}}, got {value!r:.60}')
        return items[value["$array"]]


class BlobPayload(Payload):
    """Byte blobs: listed by size, back to back, filling the message to its end."""

    listing_key = "blobs"
    hint = bytes

    def takes(self, value: Any) -> bool:
        return isinstance(value, bytes | bytearray | memoryview)

    def keep(self, value: Any) -> bytes:
        return bytes(value)

    def listing(self, items: list) -> list:
        return [len(b) for b in items]

    def parts(self, items: list) -> list[bytes]:
        return items

    def read(self, listing: list, data: memoryview, body_start: int) -> list:
        if not all(_is_json_int(n) and n >= 0 for n in listing) or body_start + sum(listing) != len(data):
            fail(
                "json.blobs",
                f"blob sizes {listing!r:.80} do not add up to the {len(data) - body_start} bytes that follow",
            )
        blobs, offset = [], body_start
        for n in listing:
            blobs.append(bytes(data[offset : offset + n]))
            offset += n
        return blobs

    def reference(self, index: int) -> dict:
        return {"$blob": index}

    def resolve(self, value: Any, items: list, path: str) -> bytes:
        if not (isinstance(value, dict) and set(value) == {"$blob"} and _is_json_int(value["$blob"])):
            fail(path, f'expected {{"$blob": index}}, got {value!r:.60}')
        if not 0 <= value["$blob"] < len(items):
            fail(path, f"blob index {value['$blob']} outside 0..{len(items) - 1}")
        return items[value["$blob"]]


def _is_json_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


@dataclass(frozen=True, eq=False)
class Codec:
    """One wire format: its framing, its message kinds, its payload and the JSON walk both ways."""

    magic: bytes
    """The 4 bytes every message starts with."""
    version: int
    """The format version in every header; a message of another version is refused."""
    kinds: tuple[type, ...]
    """Kind byte -> message dataclass; append only, never reorder (the index is on the wire)."""
    what: str
    """The format's name in errors ("protocol", "live")."""
    payload: Payload
    """What travels outside the JSON."""
    finite: bool = False
    """Whether floats must be finite: encoding refuses NaN and infinities, decoding too."""
    max_items: int | None = None
    """The longest list a tuple field may decode from; None for no bound."""
    leaf: Leaf | None = None
    """Decodes the format's own field types (a `Leaf`), tried after the payload's and floats."""

    def encode(self, message: Any) -> bytes:
        """Returns the wire bytes of `message`."""
        kind = type(message)
        if kind not in self.kinds:
            raise ProtocolError(
                f"message: expected one of {[k.__name__ for k in self.kinds]}, got {kind.__name__}"
            )
        items: list = []
        fields = self.to_json(message, items)
        doc = {"fields": fields, self.payload.listing_key: self.payload.listing(items)}
        text = json.dumps(doc, separators=(",", ":")).encode()
        return frame(self.magic, self.version, self.kinds.index(kind), text, self.payload.parts(items))

    def decode(self, data: bytes | bytearray | memoryview, max_bytes: int | None = None) -> Any:
        """Returns the message encoded in `data` (at most `max_bytes` long); ProtocolError names what is wrong."""
        data = memoryview(data).cast("B")
        if max_bytes is not None and len(data) > max_bytes:
            fail("message", f"{len(data)} bytes; at most {max_bytes} are accepted here")
        kind, doc, body_start = unframe(data, self.magic, self.version, len(self.kinds), self.what)
        key = self.payload.listing_key
        if not (isinstance(doc, dict) and set(doc) == {"fields", key} and isinstance(doc[key], list)):
            fail("json", f'expected an object with exactly "fields" and a list "{key}"')
        items = self.payload.read(doc[key], data, body_start)
        return self.from_json_dict(self.kinds[kind], doc["fields"], items)

    def kind_of(self, data: bytes | memoryview) -> type | None:
        """Returns the message class a payload's header announces, or None if it is not this format's."""
        try:
            magic, version, kind, _, _ = HEADER.unpack_from(memoryview(data).cast("B"))
        except struct.error:
            return None
        if magic != self.magic or version != self.version or kind >= len(self.kinds):
            return None
        return self.kinds[kind]

    def to_json(self, value: Any, items: list) -> Any:
        """Returns `value` as JSON-ready data, appending what travels in the payload to `items`."""
        if dataclasses.is_dataclass(value):
            return {f.name: self.to_json(getattr(value, f.name), items) for f in dataclasses.fields(value)}
        if self.payload.takes(value):
            items.append(self.payload.keep(value))
            return self.payload.reference(len(items) - 1)
        if isinstance(value, dict):
            return {k: self.to_json(v, items) for k, v in value.items()}
        if isinstance(value, tuple | list):
            return [self.to_json(v, items) for v in value]
        if self.finite and isinstance(value, float) and not math.isfinite(value):
            raise ProtocolError(f"value: {value!r} is not finite; send a finite number")
        return value

    def from_json_dict(self, cls: type, value: Any, items: list | None = None) -> Any:
        """Returns the `cls` that `to_json` made `value` (with `items`); ProtocolError names a bad field."""
        try:
            return self.from_json(cls, value, [] if items is None else items, cls.__name__)
        except ProtocolError:
            raise
        except (TypeError, ValueError, RecursionError) as exc:
            fail(cls.__name__, str(exc))

    def from_json(self, hint: Any, value: Any, items: list, path: str) -> Any:
        """Returns `value` (parsed JSON) as the type `hint` describes, payload references resolved."""

        def leaf(hint: Any, value: Any, path: str) -> Any:
            if hint is self.payload.hint:
                return self.payload.resolve(value, items, path)
            if hint is float:
                number = isinstance(value, int | float) and not isinstance(value, bool)
                if not number or (self.finite and not math.isfinite(value)):
                    fail(path, f"expected a{' finite' if self.finite else ''} number, got {value!r:.60}")
                return float(value)
            return NOT_A_LEAF if self.leaf is None else self.leaf(hint, value, path)

        return value_from_json(hint, value, path, leaf, self.max_items)
