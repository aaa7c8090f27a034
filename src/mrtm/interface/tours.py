"""The tours the guides gave and their visitors' pictures, as the interface keeps them
from ``MRTM_GUIDE_RECORD`` (plain Python).

A guide publishes a record of every item it tells; the view keeps the latest ``KEPT``.
Each second ``wants`` says what to ask for: a guide's records past the newest one heard
(a guide whose status counts more items told than that: the interface started late, or
the newest were lost), and the pictures the guides' groups name that the view lacks. A
picture is kept only from the guide whose status names it, and only while a visitor shown
names it. A record lost between two heard ones
is not asked for again.
"""
from __future__ import annotations

import threading
import time
from collections import OrderedDict
from typing import Callable, Mapping

from mrtm.collab.status import GuideStatus, Picture, RecordWant, TourRecord

__all__ = ["ToursView", "KEPT", "ASK_EVERY_S"]

#: How many records the view keeps (all guides together).
KEPT = 500
#: Seconds between two asks for the same thing.
ASK_EVERY_S = 5.0


class ToursView:
    """Records and pictures heard by ``me``; thread-safe."""

    def __init__(self, me: str, clock: Callable[[], float] = time.monotonic):
        self.me = me
        self.clock = clock
        self._records: OrderedDict[tuple[str, int], TourRecord] = OrderedDict()
        self._newest: dict[str, int] = {}
        self._pictures: dict[str, str] = {}
        self._asked: dict[str, float] = {}
        self._lock = threading.Lock()

    def on_record(self, record, named: Mapping[str, str] = {}) -> None:
        """A record heard; a picture is kept when it comes from the guide ``named`` (key ->
        the robot whose status names it) gives for its key."""
        with self._lock:
            if isinstance(record, TourRecord):
                self._records[(record.robot, record.seq)] = record
                self._records.move_to_end((record.robot, record.seq))
                while len(self._records) > KEPT:
                    self._records.popitem(last=False)
                self._newest[record.robot] = max(self._newest.get(record.robot, 0), record.seq)
            elif isinstance(record, Picture) and record.data and \
                    named.get(record.key) == record.robot:
                self._pictures[record.key] = record.data

    def wants(self, statuses: Mapping[str, GuideStatus]) -> list[RecordWant]:
        """What to ask the guides for now (see the module docstring); forgets the pictures
        no visitor shown names."""
        now = self.clock()
        named = {m.picture for s in statuses.values() for m in s.group if m.picture}
        out = []
        with self._lock:
            for key in [k for k in self._pictures if k not in named]:
                del self._pictures[key]
            for robot, s in sorted(statuses.items()):
                newest = self._newest.get(robot, 0)
                if s.told < newest:                      # the guide restarted: count again
                    newest = self._newest[robot] = 0
                if s.told > newest and self._due(f"tours:{robot}", now):
                    out.append(RecordWant(self.me, robot, newest))
            for what in [w for w in self._asked
                         if w.startswith("picture:") and w[len("picture:"):] not in named]:
                del self._asked[what]
            missing = tuple(sorted(k for k in named - set(self._pictures)
                                   if self._due(f"picture:{k}", now)))
        if missing:
            out.append(RecordWant(self.me, pictures=missing))
        return out

    def _due(self, what: str, now: float) -> bool:
        if now - self._asked.get(what, -ASK_EVERY_S) < ASK_EVERY_S:
            return False
        self._asked[what] = now
        return True

    def picture(self, key: str) -> str | None:
        with self._lock:
            return self._pictures.get(key)

    def records(self) -> list[TourRecord]:
        """Every record kept, the latest told first."""
        with self._lock:
            return sorted(self._records.values(), key=lambda r: (r.utime, r.seq), reverse=True)
