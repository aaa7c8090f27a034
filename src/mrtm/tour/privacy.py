"""A guide's visitors' data, kept only as long as it may be (plain Python).

* Retention: a visitor who left this guide's group (their tour over, or moved to another
  guide) is forgotten ``retention_s`` later: every fact naming them leaves the knowledge
  base (``KnowledgeBase.forget_participant``), and their picture goes.
* Erasure on request (``forget``, from any robot's ``mrtm-team forget``): at once; a visitor
  still touring keeps their interests and what they heard (the tour goes on), everything
  identifying goes (``erase_profile``, and their picture). The answer says whether there was anything.
* ``who``: the visitors this guide holds identifying data of.
* Compaction: every ``compact_every_s`` the tours older than ``retention_s`` whose visitors
  all left are summarised (``KnowledgeBase.compact``), so that a guide's memory stays flat
  over days of tours; a forgotten visitor also leaves the exchange's state
  (``Guide.forget``) and the guide's greetings.
Coverage figures are aggregates of what visitors heard, so erasure leaves them as they are.
"""
from __future__ import annotations

import logging
from datetime import datetime, timezone
from typing import Callable

from mrtm.collab.status import PrivacyRequest

__all__ = ["VisitorData"]

log = logging.getLogger(__name__)


class VisitorData:
    """``app``: the guide (its ``kb``, ``guide``, ``lock``, ``records``, ``members()``,
    ``present()`` and ``forgotten(pid)``); ``clock``: seconds."""

    def __init__(self, app, retention_s: float, clock: Callable[[], float],
                 compact_every_s: float = 3600.0):
        self.app = app
        self.retention_s = retention_s
        self.clock = clock
        self.compact_every_s = compact_every_s
        self._next_compact = clock() + compact_every_s
        self.compactions = 0
        self._members: set[str] = set()
        self._left: dict[str, float] = {}       # visitor -> when they left the group
        self._answered: dict[str, PrivacyRequest] = {}    # a repeated request: same answer

    def tick(self) -> list[str]:
        """Note who left the group; forget those gone past the retention time."""
        now = self.clock()
        members = set(self.app.members())
        for pid in self._members - members:
            self._left[pid] = now
        for pid in members:
            self._left.pop(pid, None)            # back in the group (returned)
        self._members = members
        due = [pid for pid, left in self._left.items() if now - left >= self.retention_s]
        for pid in due:
            del self._left[pid]
            with self.app.lock:
                self.app.kb.forget_participant(pid)
                self.app.forgotten(pid)
            log.info("%s: forgot %s, %.0f s after their tour here ended", self.app.robot,
                     pid, self.retention_s)
        if now >= self._next_compact:
            self._next_compact = now + self.compact_every_s
            self.compact(now)
        return due

    def compact(self, now: float) -> dict:
        """Summarise the tours older than the retention time whose visitors all left."""
        def stamp(t):
            return datetime.fromtimestamp(t, tz=timezone.utc).replace(tzinfo=None)
        with self.app.lock:
            done = self.app.kb.compact(stamp(now - self.retention_s), self.app.present(),
                                       forget_before=stamp(now - self.retention_s))
        self.compactions += 1
        log.info("%s: compacted its knowledge base: %s", self.app.robot, done)
        return done

    def handle(self, req: PrivacyRequest) -> PrivacyRequest | None:
        """The answer to a request (None for answers of other robots)."""
        kb, me = self.app.kb, self.app.robot
        if req.kind == "forget" and req.id in self._answered:
            return self._answered[req.id]
        if req.kind == "forget":
            with self.app.lock:
                held = kb.holds_identity(req.visitor)
                held = self.app.records.pictures.drop(req.visitor) > 0 or held
                if req.visitor in self.app.guide.roster:
                    kb.erase_profile(req.visitor)
                else:
                    held = kb.forget_participant(req.visitor) > 0 or held
                    self._left.pop(req.visitor, None)
            log.info("%s: erased %s on request %s (%s)", me, req.visitor, req.id,
                     "had data" if held else "held nothing")
            if len(self._answered) > 1000:
                self._answered.clear()
            answer = self._answered[req.id] = PrivacyRequest("forgot", req.id, me,
                                                             req.visitor, held)
            return answer
        if req.kind == "who":
            with self.app.lock:
                held = tuple(sorted(p.id for p in kb.participants()
                                    if kb.holds_identity(p.id)))
            return PrivacyRequest("holds", req.id, me, visitors=held)
        return None
