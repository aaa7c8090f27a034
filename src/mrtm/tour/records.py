"""What a guide shows of its tours and keeps of its visitors' pictures (plain Python; on
the team bus: ``MRTM_GUIDE_RECORD``, ``mrtm.wire.collab_codec``).

* A record of every item told (its number, when, where, the topic, who heard it), the
  latest ``TOLD_KEPT`` kept: the Robot Guide Interface lists them, and asks for the ones
  it missed (a ``RecordWant`` naming this guide). The latest ``TOLD_KEPT`` of the other
  guides' are kept too (``heard``): what a visitor handed over heard from their last guide
  after the exchange's delta left (``unheard``).
* The pictures of its visitors (``mrtm.tour.visitors.PictureStore``): given to whoever
  asks for one by its key; one its group's profiles name and it lacks (a visitor handed
  over by another guide) it asks for, every ``WANT_EVERY_S`` at most.
"""
from __future__ import annotations

import time
from collections import deque
from typing import Callable, Mapping

from mrtm.collab.status import Picture, RecordWant, TourRecord
from mrtm.tour.visitors import PictureStore

__all__ = ["GuideRecords", "TOLD_KEPT", "WANT_EVERY_S"]

#: How many of the latest items told a guide keeps.
TOLD_KEPT = 200
#: Seconds between two asks for the same missing picture.
WANT_EVERY_S = 10.0


class GuideRecords:
    """Guide ``robot``'s records; ``publish(record)`` puts one on the team bus."""

    def __init__(self, robot: str, publish: Callable[[object], None] = lambda r: None,
                 clock: Callable[[], float] = time.monotonic):
        self.robot = robot
        self.publish = publish
        self.clock = clock
        self.told: deque[TourRecord] = deque(maxlen=TOLD_KEPT)
        self.heard: deque[TourRecord] = deque(maxlen=TOLD_KEPT)   # the others' latest
        self.pictures = PictureStore()
        self._asked: dict[str, float] = {}

    def told_item(self, seq: int, utime: int, place: str, topic: str, content: str,
                  members: tuple[str, ...]) -> TourRecord:
        record = TourRecord(self.robot, seq, utime, place, topic, content, tuple(members))
        self.told.append(record)
        self.publish(record)
        return record

    def unheard(self, group, contents) -> list[tuple[TourRecord, tuple[str, ...]]]:
        """Of the latest items other guides told (``heard``, still among ``contents``),
        each with the members of ``group`` (Participants) who heard it and whose knowledge
        here lacks it: a visitor handed over while their last guide was telling it."""
        out = []
        for r in self.heard:
            if r.content in contents:
                pids = tuple(p.id for p in group
                             if p.id in r.members and r.content not in p.knowledge)
                if pids:
                    out.append((r, pids))
        return out

    def handle(self, record, named: Mapping[str, str]) -> None:
        """A record heard on the bus. ``named``: picture key -> visitor, of the profiles
        this guide's group holds (a picture is kept only when one of them names it and this
        guide asked for it)."""
        if isinstance(record, Picture):
            # kept only when asked for (``want``) and still named: nobody sends one unasked
            if record.data and record.key in named and record.key in self._asked \
                    and self.pictures.get(record.key) is None:
                self.pictures.add(named[record.key], record.data, record.key)
                del self._asked[record.key]
            return
        if not isinstance(record, RecordWant) or record.robot == self.robot:
            return
        if record.asked == self.robot:
            for told in list(self.told):
                if told.seq > record.since:
                    self.publish(told)
        for key in record.pictures:
            data = self.pictures.get(key)
            if data is not None:
                self.publish(Picture(self.robot, key, data))

    def want(self, named: Mapping[str, str]) -> RecordWant | None:
        """The ask for the pictures ``named`` that this guide lacks (None when there are
        none, or all were asked for lately)."""
        now = self.clock()
        missing = tuple(sorted(k for k in named if self.pictures.get(k) is None
                               and now - self._asked.get(k, -WANT_EVERY_S) >= WANT_EVERY_S))
        for key in [k for k in self._asked if k not in named]:
            del self._asked[key]
        if not missing:
            return None
        for key in missing:
            self._asked[key] = now
        return RecordWant(self.robot, pictures=missing)
