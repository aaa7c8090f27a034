"""The team bus (or a robot's local bus) over LCM, with a receive thread that can stop.

URLs as LCM takes them: ``udpm://GROUP:PORT?ttl=N`` (multicast: one LAN, or one host with
ttl=0), ``memq://`` (in-process), ``file://`` (a log).
"""
from __future__ import annotations

import logging
import re
import threading

import lcm

from mrtm.core.errors import ConfigError
from mrtm.teambus.transport import RECEIVE_QUEUE, BusCounters, BusError, deliver

__all__ = ["LcmTransport", "check_url", "open_transport", "SCHEMES"]

log = logging.getLogger(__name__)

SCHEMES = ("udpm", "memq", "file")
#: Messages LCM queues per subscription while its handler is busy (then drops).
QUEUE_CAPACITY = RECEIVE_QUEUE
#: Socket receive buffer asked of the kernel for a udpm bus (the default, about 200 kB,
#: holds some 270 small datagrams: a burst on a loaded machine overflows it).
RECV_BUF_BYTES = 2 * 1024 * 1024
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
    """An LCM instance on ``url``; handlers run on its receive thread."""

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
        self._thread = threading.Thread(target=self._run, daemon=True, name="lcm-rx")
        self._thread.start()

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
        if self._thread is not threading.current_thread():
            self._thread.join(2)

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self._lcm.handle_timeout(100)
            except Exception:  # a broken handler or packet must not kill the bus
                log.exception("LCM receive loop")
        # Python's LCM has no close: its sockets go with its last reference, dropped here,
        # once no handle() runs. Kept, every closed transport held six descriptors, and a
        # long run passed select()'s limit of 1024 and crashed inside LCM.
        self._subs.clear()
        self._lcm = None
