"""``Transport`` over a real LCM bus, with a receive thread that can stop."""
from __future__ import annotations

import logging
import threading

import lcm

from mrtm.bus.transport import BusCounters, BusError

__all__ = ["LcmTransport"]

log = logging.getLogger(__name__)

#: Messages LCM queues per subscription while its handler is busy (then drops).
QUEUE_CAPACITY = 2000
#: Socket receive buffer asked of the kernel for a udpm bus (the default, about 200 kB,
#: holds some 270 small datagrams: a burst on a loaded machine overflows it).
RECV_BUF_BYTES = 2 * 1024 * 1024


def with_receive_buffer(url: str) -> str:
    """``url`` with LCM's ``recv_buf_size`` option set for a udpm bus, unless it has one."""
    if not url.startswith("udpm://") or "recv_buf_size=" in url:
        return url
    return f"{url}{'&' if '?' in url else '?'}recv_buf_size={RECV_BUF_BYTES}"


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
        self.counters.count_sent(channel, len(data))
        self._lcm.publish(channel, data)

    def subscribe(self, pattern: str, handler) -> None:
        """``pattern`` is a regex over whole channel names (LCM's own matching)."""
        def on_message(channel, data, handler=handler):
            self.counters.count_received(channel, len(data))
            try:
                handler(channel, data)
            except Exception:  # a handler bug must not stop the receive loop
                log.exception("handler for %s raised", channel)
        sub = self._lcm.subscribe(pattern, on_message)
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
