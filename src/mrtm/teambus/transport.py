"""The transport contract of the team bus, the counters every transport keeps, and an
in-memory bus for unit tests. Every transport (memory, LCM, Zenoh) passes the same contract
suite, ``tests/teambus/test_transport_contract.py``."""
from __future__ import annotations

import logging
import queue
import re
import threading
from collections import Counter
from typing import Callable, Protocol

from mrtm.core.errors import MrtmError

__all__ = ["Transport", "MemoryBus", "MemoryTransport", "BusCounters", "BusError",
           "MAX_MESSAGE", "dispatch"]

log = logging.getLogger(__name__)

Handler = Callable[[str, bytes], None]


class BusError(MrtmError, RuntimeError):
    """A bus that cannot be opened or used; the message names the URL and the fix."""


class Transport(Protocol):
    """What the team bus needs of a transport.

    * ``publish(channel, data)``: hand ``data`` (bytes, up to ``MAX_MESSAGE``) to every
      subscription on the bus whose pattern matches ``channel``, **this transport's own
      included** (a sender hears itself, as LCM multicast does: code that must ignore its
      own messages checks the sender id). Best effort: a message may be lost (UDP) but is
      never altered or delivered twice by the transport; no order between channels.
      ``BusError`` when the channel cannot be carried or the transport is closed.
    * ``subscribe(pattern, handler)``: ``pattern`` is a regex matched against whole channel
      names (``re.fullmatch``). ``handler(channel, data)`` runs on the transport's receive
      thread, one message at a time for the whole transport; an exception in a handler is
      logged and delivery goes on. A subscription receives what is published after it.
    * ``close()``: stop receiving and release the bus; idempotent.
    * ``counters``: ``BusCounters``: messages and bytes (payload plus channel name) sent, and
      received by subscriptions (a message two subscriptions match counts twice); drops by
      reason, counted by whoever drops.
    * ``url``: what it was opened with.
    """

    url: str
    counters: "BusCounters"

    def publish(self, channel: str, data: bytes) -> None: ...

    def subscribe(self, pattern: str, handler: Handler) -> None: ...

    def close(self) -> None: ...


#: Largest message a transport must carry: a signed envelope around the largest payload
#: (mrtm.security.signing.MAX_ENVELOPE is under it).
MAX_MESSAGE = 80 * 1024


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


#: Messages a transport queues for its handlers while they are busy (then drops, counted
#: ``queue_full``): LCM's per subscription, Zenoh's for the session.
RECEIVE_QUEUE = 2000
#: The longest message any transport takes (a signed envelope is at most 64 KiB and a
#: little); a longer one is dropped (``oversized``) before it is queued or verified.
MAX_MESSAGE_BYTES = 80 * 1024


def deliver(handler, channel: str, data: bytes, counters: "BusCounters | None" = None) -> None:
    """Hand one message to its handler, the one way every transport does: counted as
    received (when ``counters``), a raising handler logged, never fatal to the receive
    loop."""
    if counters is not None:
        counters.count_received(channel, len(data))
    try:
        handler(channel, data)
    except Exception:  # a handler bug must not stop the receive loop
        log.exception("handler for %s raised", channel)


def dispatch(subs, channel: str, data: bytes, counters: "BusCounters") -> None:
    """Hand a message to every handler whose pattern matches its channel (``deliver``)."""
    for regex, handler in subs:
        if regex.fullmatch(channel):
            deliver(handler, channel, data, counters)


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

    url = "memory:"

    def __init__(self, bus: MemoryBus):
        self._bus = bus
        self._subs: list[tuple[re.Pattern, Handler]] = []
        self._inbox: queue.Queue = queue.Queue()
        self._closed = False
        self.counters = BusCounters()
        self._thread = threading.Thread(target=self._run, daemon=True, name="memory-bus")
        self._thread.start()

    def publish(self, channel: str, data: bytes) -> None:
        if self._closed:
            raise BusError(f"publish on {channel}: the memory transport is closed")
        self.counters.count_sent(channel, len(data))
        self._bus._deliver(channel, bytes(data))

    def subscribe(self, pattern: str, handler: Handler) -> None:
        self._subs.append((re.compile(pattern), handler))

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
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
            dispatch(list(self._subs), channel, data, self.counters)
