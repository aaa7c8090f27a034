"""Carry the team bus from one transport to another, unchanged: robots on a multicast LAN
(LCM) and robots reached over Zenoh are one team through one relay process, and a mirror
republishes the team bus onto a local LCM bus for lcm-spy.

Messages travel as they are, signed envelopes included, so that every receiver's replay
window, signature check and drift check work end to end; the relay needs no key. A
transport hears its own messages, so what the relay publishes on a side comes back to it
there: it recognises that echo by its bytes and drops it, once. Run one relay between two
transports: two would carry each message twice.
"""
from __future__ import annotations

import threading
import time
from collections import Counter
from typing import Callable

from mrtm.teambus import channels

__all__ = ["Relay", "TEAM_CHANNELS"]

#: What a relay carries: the team bus's channels (not LCM's own LCM_SELF_TEST, say).
TEAM_CHANNELS = channels.TEAM


class _Echoes:
    """Digests of messages published on one side, not yet heard back (a multiset that
    forgets after ``ttl_s``)."""

    def __init__(self, ttl_s: float, clock: Callable[[], float]):
        self.ttl_s = ttl_s
        self.clock = clock
        self._pending: Counter = Counter()
        self._order: list[tuple[float, int]] = []
        self._lock = threading.Lock()

    def sent(self, key: int) -> None:
        with self._lock:
            self._pending[key] += 1
            self._order.append((self.clock() + self.ttl_s, key))
            self._forget()

    def heard(self, key: int) -> bool:
        """True (and forgotten) when ``key`` is an echo of a message sent on this side."""
        with self._lock:
            self._forget()
            if self._pending[key] > 0:
                self._pending[key] -= 1
                return True
            return False

    def _forget(self) -> None:
        now = self.clock()
        drop = 0
        while drop < len(self._order) and self._order[drop][0] <= now:
            key = self._order[drop][1]
            if self._pending[key] > 0:
                self._pending[key] -= 1
            drop += 1
        if drop:
            del self._order[:drop]
            self._pending = +self._pending


class Relay:
    """Everything on ``a`` (channels matching ``pattern``) is published on ``b``, and with
    ``both_ways`` everything on ``b`` on ``a``. ``counters``: messages carried each way and
    echoes dropped."""

    def __init__(self, a, b, both_ways: bool = True, pattern: str = TEAM_CHANNELS,
                 echo_ttl_s: float = 5.0, clock: Callable[[], float] = time.monotonic):
        self.a, self.b = a, b
        self.counters: Counter = Counter()
        self._echoes = {id(a): _Echoes(echo_ttl_s, clock), id(b): _Echoes(echo_ttl_s, clock)}
        a.subscribe(pattern, self._carry(a, b, "a_to_b"))
        if both_ways:
            b.subscribe(pattern, self._carry(b, a, "b_to_a"))

    def _carry(self, src, dst, name: str):
        src_echoes, dst_echoes = self._echoes[id(src)], self._echoes[id(dst)]

        def on_message(channel: str, data: bytes) -> None:
            key = hash((channel, data))
            if src_echoes.heard(key):
                self.counters["echoes"] += 1
                return
            dst_echoes.sent(key)
            dst.publish(channel, data)
            self.counters[name] += 1
        return on_message

    def close(self) -> None:
        for t in (self.a, self.b):
            t.close()
