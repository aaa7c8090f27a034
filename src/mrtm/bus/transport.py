"""Transport interface, an in-memory bus, and the counters every transport keeps."""
from __future__ import annotations

import logging
import queue
import re
import threading
from collections import Counter
from typing import Callable, Protocol

from mrtm.core.errors import MrtmError

__all__ = ["Transport", "MemoryBus", "MemoryTransport", "BusCounters", "BusError"]

log = logging.getLogger(__name__)

Handler = Callable[[str, bytes], None]


class BusError(MrtmError, RuntimeError):
    """A bus that cannot be opened or used; the message names the URL and the fix."""


class Transport(Protocol):
    """Publish bytes on a channel; receive on channels matching a regex."""

    def publish(self, channel: str, data: bytes) -> None: ...

    def subscribe(self, pattern: str, handler: Handler) -> None: ...

    def close(self) -> None: ...


class BusCounters:
    """Thread-safe counts: messages and bytes in and out, and drops by reason."""

    def __init__(self):
        self._lock = threading.Lock()
        self.sent = Counter()
        self.received = Counter()
        self.dropped = Counter()

    def count_sent(self, channel: str, nbytes: int) -> None:
        with self._lock:
            self.sent["messages"] += 1
            self.sent["bytes"] += nbytes + len(channel)

    def count_received(self, channel: str, nbytes: int) -> None:
        with self._lock:
            self.received["messages"] += 1
            self.received["bytes"] += nbytes + len(channel)

    def drop(self, reason: str) -> None:
        with self._lock:
            self.dropped[reason] += 1

    def snapshot(self) -> dict:
        with self._lock:
            return {"sent": dict(self.sent), "received": dict(self.received),
                    "dropped": dict(self.dropped)}


def dispatch(subs, channel: str, data: bytes) -> None:
    """Hand a message to every matching handler; a raising handler is logged, not fatal."""
    for regex, handler in subs:
        if regex.fullmatch(channel):
            try:
                handler(channel, data)
            except Exception:  # a handler bug must not stop the receive loop
                log.exception("handler for %s raised", channel)


class MemoryBus:
    """An in-process bus; every attached transport sees what the others publish (and its
    own messages, as LCM multicast does), delivered on each transport's own thread."""

    def __init__(self):
        self._lock = threading.Lock()
        self._members: list[MemoryTransport] = []

    def transport(self) -> "MemoryTransport":
        t = MemoryTransport(self)
        with self._lock:
            self._members.append(t)
        return t

    def _deliver(self, channel: str, data: bytes) -> None:
        with self._lock:
            members = list(self._members)
        for t in members:
            t._inbox.put((channel, data))

    def _leave(self, t: "MemoryTransport") -> None:
        with self._lock:
            if t in self._members:
                self._members.remove(t)


class MemoryTransport:
    """One member of a ``MemoryBus``."""

    def __init__(self, bus: MemoryBus):
        self._bus = bus
        self._subs: list[tuple[re.Pattern, Handler]] = []
        self._inbox: queue.Queue = queue.Queue()
        self.counters = BusCounters()
        self._thread = threading.Thread(target=self._run, daemon=True, name="memory-bus")
        self._thread.start()

    def publish(self, channel: str, data: bytes) -> None:
        self.counters.count_sent(channel, len(data))
        self._bus._deliver(channel, bytes(data))

    def subscribe(self, pattern: str, handler: Handler) -> None:
        self._subs.append((re.compile(pattern), handler))

    def close(self) -> None:
        self._bus._leave(self)
        self._inbox.put(None)
        if self._thread is not threading.current_thread():
            self._thread.join(2)

    def _run(self) -> None:
        while True:
            item = self._inbox.get()
            if item is None:
                return
            channel, data = item
            self.counters.count_received(channel, len(data))
            dispatch(list(self._subs), channel, data)
