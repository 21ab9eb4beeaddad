"""`NextRoom`: the next episode's room, sampled on a worker thread while the current one plays.

Sampling a `RoomSpec` (rejection sampling of the layout, furniture and objects) takes 5-70 ms, most of a new
episode's cost; done on the shared stepper thread it stalled every session. The stepper now only builds the
sampled spec (`Playroom.reset(spec)`: MJCF, compile and GL upload, which must stay on the thread that owns
the GL context). Rooms asked for by seed or RoomSpec JSON are made on the request's thread (`room_for`).
"""

from __future__ import annotations

import concurrent.futures
import threading

from sim.room_spec import RoomSpec
from sim.sampling import sample_room

_POOL = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="next-room")
"""One worker for every session of the process: sampling is Python, so more threads would only contend."""


def room_for(seed: int | None, roomspec_json: str = "") -> RoomSpec | None:
    """Returns the room a request asks for (its RoomSpec JSON, else its seed), or None to take the next one."""
    if roomspec_json:
        try:
            return RoomSpec.from_json(roomspec_json)
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"NewEpisode.roomspec_json: not a valid RoomSpec ({exc})") from exc
    return sample_room(seed) if seed is not None else None


class NextRoom:
    """Holds the room of a seed drawn in advance; `prepare(seed)`, later `take()`."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._future: concurrent.futures.Future | None = None

    def prepare(self, seed: int) -> None:
        """Starts sampling the room of `seed` in the background."""
        with self._lock:
            self._future = _POOL.submit(sample_room, seed)

    @property
    def ready(self) -> bool:
        """Whether a prepared room is waiting (sampled or being sampled)."""
        return self._future is not None

    def take(self) -> RoomSpec:
        """Returns the prepared room, waiting for it if it is still being sampled."""
        with self._lock:
            future, self._future = self._future, None
        if future is None:
            raise RuntimeError("NextRoom.take: no room prepared; call prepare(seed) first")
        return future.result()
