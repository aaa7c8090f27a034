"""The team bus, whatever carries it, in LCM's own tools: an LCM event log (``lcm-logger``'s
format, read by ``lcm-logplayer`` and ``lcm-spy``) written from any transport, and a mirror
onto a local LCM URL for a live ``lcm-spy``."""
from __future__ import annotations

import threading
import time

import lcm

from mrtm.lcmbus.transport import LcmTransport
from mrtm.teambus.relay import TEAM_CHANNELS, Relay

__all__ = ["Recorder", "mirror"]


class Recorder:
    """Writes every team-bus message heard on ``transport`` to the LCM event log ``path``,
    as it travels (signature trailer included, as lcm-logger would)."""

    def __init__(self, transport, path, pattern: str = TEAM_CHANNELS):
        self.transport = transport
        self.path = str(path)
        self.messages = 0
        self._log = lcm.EventLog(self.path, "w", overwrite=True)
        self._lock = threading.Lock()
        self._closed = False
        transport.subscribe(pattern, self._write)

    def _write(self, channel: str, data: bytes) -> None:
        with self._lock:
            if self._closed:
                return
            self._log.write_event(int(time.time() * 1e6), channel, data)
            self.messages += 1

    def close(self) -> None:
        with self._lock:
            if not self._closed:
                self._closed = True
                self._log.close()


def mirror(transport, lcm_url: str) -> Relay:
    """Republish the team bus heard on ``transport`` onto the LCM bus ``lcm_url`` (one way:
    nothing published there reaches the team)."""
    return Relay(transport, LcmTransport(lcm_url), both_ways=False)
