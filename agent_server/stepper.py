"""`Stepper`: the one thread that owns every session's simulator and steps them all in real time.

MuJoCo's offscreen rendering uses one OpenGL context per process, current on one thread at a time, so
every simulator is built, stepped, rendered and closed here; other threads hand it jobs (`call`). The
loop keeps an absolute schedule (tick k starts at t0 + k / hz), so the rate never drifts; a tick that runs
late is not repeated, and a backlog of more than `MAX_BEHIND` periods is dropped and counted.
"""

from __future__ import annotations

import collections
import concurrent.futures
import logging
import threading
import time
from collections.abc import Callable
from typing import Any

log = logging.getLogger("agent_server")
MAX_BEHIND = 3
"""Periods the loop may fall behind before it gives up catching up (and counts a late tick)."""


class Stepper:
    """Runs `tick()` of every registered session once per period, and jobs between ticks."""

    def __init__(self, hz: int) -> None:
        self.period_s = 1.0 / hz
        self.sessions: dict[str, Any] = {}
        self.late_ticks = 0
        self.tick_ms: collections.deque[float] = collections.deque(maxlen=10_000)
        self.job_ms: collections.deque[tuple[float, float, float]] = collections.deque(maxlen=10_000)
        """(start perf_counter s, wall ms, this thread's CPU ms) of each job: what it cost every session's
        loop (CPU time is what the job itself needed, whatever else the machine was doing)."""
        self._jobs: collections.deque = collections.deque()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="stepper", daemon=True)

    def start(self) -> Stepper:
        """Starts the loop thread."""
        self._thread.start()
        return self

    def stop(self) -> None:
        """Runs the queued jobs, then stops the loop."""
        self._stop.set()
        self._thread.join(timeout=30.0)

    def call(self, job: Callable[[], Any], timeout_s: float = 30.0) -> Any:
        """Runs `job` on the loop thread between ticks and returns its result (or raises its error)."""
        if threading.current_thread() is self._thread:
            return job()
        if not self._thread.is_alive():
            raise RuntimeError("the server is stopping; no more requests")
        future: concurrent.futures.Future = concurrent.futures.Future()
        self._jobs.append((job, future))
        return future.result(timeout=timeout_s)

    def _run_jobs(self) -> None:
        while self._jobs:
            job, future = self._jobs.popleft()
            began, cpu = time.perf_counter(), time.thread_time()
            try:
                future.set_result(job())
            except Exception as exc:  # goes back to the requester, as an error reply
                future.set_exception(exc)
            finally:
                now = time.perf_counter()
                self.job_ms.append((began, (now - began) * 1e3, (time.thread_time() - cpu) * 1e3))

    def _run(self) -> None:
        period = self.period_s
        next_t = time.perf_counter()
        while not self._stop.is_set():
            self._run_jobs()
            began = time.perf_counter()
            for session in list(self.sessions.values()):
                try:
                    session.tick()  # never raises; if it ever does, the other sessions still step
                except Exception:
                    log.exception("a session's tick raised; the stepper goes on")
            self.tick_ms.append((time.perf_counter() - began) * 1e3)
            next_t += period
            delay = next_t - time.perf_counter()
            if delay > 0:
                self._stop.wait(delay)
            elif delay < -MAX_BEHIND * period:
                self.late_ticks += 1
                next_t = time.perf_counter()
        self._run_jobs()
