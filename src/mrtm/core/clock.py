"""Clocks injected into the core and the simulated robot.

A clock has ``now()`` (seconds) and ``wait(event, timeout)``, which waits up to ``timeout``
seconds of *its own* time for a ``threading.Event`` and returns whether it is set.

* ``WallClock``: real time, ``time.time()`` (deadlines on the team bus are epoch times).
* ``ScaledClock``: simulated time that runs ``scale`` times faster than real time.
* ``ManualClock``: time moves only when a test advances it (or waits on it); actions
  scheduled with ``call_at`` run, in time order, as time passes them.
"""
from __future__ import annotations

import heapq
import itertools
import threading
import time
from typing import Callable, Protocol

__all__ = ["Clock", "WallClock", "ScaledClock", "ManualClock", "shared_sim_clock"]

#: Environment of a simulated day shared by several processes: the wall time (epoch
#: seconds) at which simulated time starts, and how much faster it runs.
SIM_EPOCH_ENV = "MRTM_SIM_EPOCH"
SIM_SCALE_ENV = "MRTM_TIME_SCALE"


class Clock(Protocol):
    def now(self) -> float: ...

    def wait(self, event: threading.Event, timeout: float) -> bool: ...


class WallClock:
    """Real time since the epoch."""

    def now(self) -> float:
        return time.time()

    def wait(self, event: threading.Event, timeout: float) -> bool:
        return event.wait(max(0.0, timeout))


class ScaledClock:
    """Simulated time: starts at ``start`` (default: now) and runs ``scale`` times faster
    than ``real`` (a monotonic real clock, injectable for tests), counted from ``real0``
    (default: ``real()`` now)."""

    def __init__(self, scale: float = 1.0, start: float | None = None,
                 real: Callable[[], float] = time.monotonic, real0: float | None = None):
        if scale <= 0:
            raise ValueError(f"time scale must be positive, not {scale}")
        self.scale = float(scale)
        self._real = real
        self._real0 = real() if real0 is None else float(real0)
        self._sim0 = time.time() if start is None else float(start)

    def now(self) -> float:
        return self._sim0 + (self._real() - self._real0) * self.scale

    def wait(self, event: threading.Event, timeout: float) -> bool:
        return event.wait(max(0.0, timeout) / self.scale)


def shared_sim_clock(default_scale: float = 1.0, environ=None) -> "ScaledClock":
    """The simulated time every process of a demo agrees on: with MRTM_SIM_EPOCH set,
    ``now = epoch + (time.time() - epoch) * MRTM_TIME_SCALE``; otherwise a ScaledClock
    of ``default_scale`` from now."""
    import os
    env = os.environ if environ is None else environ
    if SIM_EPOCH_ENV not in env:
        return ScaledClock(default_scale)
    epoch = float(env[SIM_EPOCH_ENV])
    scale = float(env.get(SIM_SCALE_ENV, default_scale))
    return ScaledClock(scale, start=epoch, real=time.time, real0=epoch)


class ManualClock:
    """Deterministic time for tests. ``wait`` on an unset event advances time (running any
    scheduled actions) until the event is set or the timeout is used up; with
    ``real_waits`` it waits that long in real time instead and time stands still (for
    threads that answer each other while the test reads the clock)."""

    def __init__(self, start: float = 0.0, real_waits: bool = False):
        self._now = float(start)
        self._real_waits = real_waits
        self._lock = threading.RLock()
        self._actions: list[tuple[float, int, Callable[[], None]]] = []
        self._order = itertools.count()

    def now(self) -> float:
        with self._lock:
            return self._now

    def call_at(self, when: float, action: Callable[[], None]) -> None:
        """Run ``action`` when time reaches ``when`` (at once if already past)."""
        with self._lock:
            heapq.heappush(self._actions, (float(when), next(self._order), action))
        self._run_due()

    def advance(self, seconds: float) -> None:
        self.advance_to(self.now() + seconds)

    def advance_to(self, when: float) -> None:
        """Move time forward to ``when``, running due actions in time order."""
        while True:
            with self._lock:
                if self._actions and self._actions[0][0] <= when:
                    t, _, action = heapq.heappop(self._actions)
                    self._now = max(self._now, t)
                else:
                    self._now = max(self._now, when)
                    return
            action()

    def wait(self, event: threading.Event, timeout: float) -> bool:
        if self._real_waits:
            return event.wait(max(0.0, timeout))
        end = self.now() + max(0.0, timeout)
        while not event.is_set():
            with self._lock:
                nxt = self._actions[0][0] if self._actions else None
            if nxt is None or nxt > end:
                self.advance_to(end)
                break
            self.advance_to(nxt)
        return event.is_set()

    def _run_due(self) -> None:
        self.advance_to(self.now())
