"""The team bus (or a robot's local bus) over LCM, with receive threads that can stop.

URLs as LCM takes them: ``udpm://GROUP:PORT?ttl=N`` (multicast: one LAN, or one host with
ttl=0), ``memq://`` (in-process), ``file://`` (a log).

Leader and followers: one thread at a time reads the bus and runs the handlers, in the
order the messages came. A handler may ask for work to run on its own thread after the
message (``mrtm.teambus.transport.run_after``: an MRTM's execution of a request): the
thread then lets a follower read the bus and does the work, with no hand-off to a worker
on the call's path; a follower is started when none waits, up to ``MAX_RECEIVERS``.
"""
from __future__ import annotations

import logging
import re
import threading
import time

import lcm

from mrtm.core.errors import ConfigError
from mrtm.teambus.transport import (RECEIVE_QUEUE, BusCounters, BusError, _receiving,
                                    deliver)

__all__ = ["LcmTransport", "check_url", "open_transport", "SCHEMES"]

log = logging.getLogger(__name__)

SCHEMES = ("udpm", "memq", "file")
#: Messages LCM queues per subscription while its handler is busy (then drops).
QUEUE_CAPACITY = RECEIVE_QUEUE
#: Socket receive buffer asked of the kernel for a udpm bus (the default, about 200 kB,
#: holds some 270 small datagrams: a burst on a loaded machine overflows it).
RECV_BUF_BYTES = 2 * 1024 * 1024
#: Receive threads at most: as many handlers' work running at once as the bus runs itself
#: (more go to the caller's pool, ``run_after`` saying False).
MAX_RECEIVERS = 8
_UDPM = re.compile(r"udpm://(\d{1,3}(?:\.\d{1,3}){3}):(\d{1,5})(?:\?(.*))?")


def check_url(url: str) -> None:
    """ConfigError naming what is wrong with an LCM URL."""
    if url.startswith(("memq://", "file://")):
        return
    m = _UDPM.fullmatch(url)
    if m is None:
        raise ConfigError(f"an LCM URL is udpm://GROUP:PORT?ttl=N (or memq://, file://), "
                          f"not {url!r}")
    group, port = m.group(1), int(m.group(2))
    first = int(group.split(".")[0])
    if not 224 <= first <= 239 or any(int(b) > 255 for b in group.split(".")):
        raise ConfigError(f"{url!r}: {group} is not a multicast group (224.0.0.0/4)")
    if not 0 < port < 65536:
        raise ConfigError(f"{url!r}: port {port} is not 1..65535")


def with_receive_buffer(url: str) -> str:
    """``url`` with LCM's ``recv_buf_size`` option set for a udpm bus, unless it has one."""
    if not url.startswith("udpm://") or "recv_buf_size=" in url:
        return url
    return f"{url}{'&' if '?' in url else '?'}recv_buf_size={RECV_BUF_BYTES}"


def open_transport(url: str) -> "LcmTransport":
    return LcmTransport(url)


class LcmTransport:
    """An LCM instance on ``url``; handlers run on its receive threads, one at a time."""

    def __init__(self, url: str):
        self.url = url
        try:
            self._lcm = lcm.LCM(with_receive_buffer(url))
        except (IOError, RuntimeError) as exc:
            raise BusError(f"cannot open LCM bus {url!r}: {exc} (a udpm bus needs a "
                           "multicast route, e.g. ip route add 224.0.0.0/4 dev lo)") from exc
        self.counters = BusCounters()
        self._subs = []
        self._stop = threading.Event()
        self._reading = threading.Lock()      # held by the thread that reads the bus
        self._state = threading.Lock()
        self._threads: list[threading.Thread] = []
        self._free = 0          # receive threads not doing a handler's work: lead or wait
        self._alive = 0
        with self._state:
            self._start_receiver()

    def publish(self, channel: str, data: bytes) -> None:
        lc = self._lcm            # held while it publishes: the receive thread may let go
        if self._stop.is_set() or lc is None:
            raise BusError(f"publish on {channel}: the LCM bus {self.url} is closed")
        self.counters.count_sent(channel, len(data))
        lc.publish(channel, data)

    def subscribe(self, pattern: str, handler) -> None:
        """``pattern`` is a regex over whole channel names (LCM's own matching)."""
        def on_message(channel, data, handler=handler):
            deliver(handler, channel, data, self.counters)
        lc = self._lcm
        if self._stop.is_set() or lc is None:
            raise BusError(f"subscribe to {pattern}: the LCM bus {self.url} is closed")
        sub = lc.subscribe(pattern, on_message)
        # LCM drops what is queued beyond a subscription's capacity (30 by default) while
        # the handler runs: a burst on a loaded machine would be lost without a trace
        sub.set_queue_capacity(QUEUE_CAPACITY)
        self._subs.append(sub)

    def close(self) -> None:
        self._stop.set()
        end = time.monotonic() + 2
        for t in list(self._threads):
            if t is not threading.current_thread():
                t.join(max(0.0, end - time.monotonic()))

    def defer(self, fn) -> bool:
        """``fn`` after the message this receive thread is handling (``run_after``)."""
        if getattr(_receiving, "work", None) is not None:
            return False
        with self._state:
            if self._free < 2:          # this thread and one to read the bus after it
                if len(self._threads) >= MAX_RECEIVERS or self._stop.is_set():
                    return False
                self._start_receiver()
            self._free -= 1
        _receiving.work = fn
        return True

    def _start_receiver(self) -> None:
        """One more receive thread (``_state`` held)."""
        t = threading.Thread(target=self._run, daemon=True,
                             name=f"lcm-rx{len(self._threads) or ''}")
        self._threads.append(t)
        self._free += 1
        self._alive += 1
        t.start()

    def _run(self) -> None:
        _receiving.loop = self
        while not self._stop.is_set():
            with self._reading:
                if self._stop.is_set():
                    break
                _receiving.work = None
                try:
                    self._lcm.handle_timeout(100)
                except Exception:  # a broken handler or packet must not kill the bus
                    log.exception("LCM receive loop")
                work, _receiving.work = _receiving.work, None
            if work is not None:        # a follower reads the bus meanwhile
                try:
                    work()
                except Exception:
                    log.exception("work after a message")
                with self._state:
                    self._free += 1
        with self._state:
            self._alive -= 1
            last = self._alive == 0
        # Python's LCM has no close: its sockets go with its last reference, dropped here,
        # once no handle() runs. Kept, every closed transport held six descriptors, and a
        # long run passed select()'s limit of 1024 and crashed inside LCM.
        if last:
            self._subs.clear()
            self._lcm = None
