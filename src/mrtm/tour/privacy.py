"""A guide's visitors' data, kept only as long as it may be (plain Python).

* Retention: a visitor who left this guide's group (their tour over, or moved to another
  guide) is forgotten ``retention_s`` later: every fact naming them leaves the knowledge
  base (``KnowledgeBase.forget_participant``), and their picture goes.
* Erasure on request (``forget``, from any robot's ``mrtm-team forget``): at once; a visitor
  still touring keeps their interests and what they heard (the tour goes on), everything
  identifying goes (``erase_profile``, and their picture), and so does what a returning
  visitor heard on earlier visits (``mrtm.tour.history``): their code finds nothing any
  more. The answer says whether there was anything.
* Erasure lasts: a guide keeps the visitors it erased (``ERASED_KEPT``, for
  ``ERASED_TTL_S``) and takes no identifying data of them again (an exchange that brings a
  profile back has it erased at once, ``enforce``); it tells a guide it hears again after a
  silence (back from a cut or a restart) whom it erased (``erased``, on MRTM_PRIVACY), and
  that guide erases them too.
* ``who``: the visitors this guide holds identifying data of.
* Compaction: every ``compact_every_s`` the tours older than ``retention_s`` whose visitors
  all left are summarised (``KnowledgeBase.compact``), so that a guide's memory stays flat
  over days of tours; a forgotten visitor also leaves the exchange's state
  (``Guide.forget``) and the guide's greetings.
Coverage figures are aggregates of what visitors heard, so erasure leaves them as they are.
"""
from __future__ import annotations

import logging
from collections import OrderedDict
from datetime import datetime, timezone
from typing import Callable

from mrtm.collab.status import MAX_ERASED, PrivacyRequest

__all__ = ["VisitorData", "ERASED_KEPT", "ERASED_TTL_S"]

log = logging.getLogger(__name__)
#: The erasures a guide remembers, and for how long (seconds): far beyond any retention.
ERASED_KEPT = 10_000
ERASED_TTL_S = 90 * 24 * 3600.0


class VisitorData:
    """``app``: the guide (its ``kb``, ``guide``, ``lock``, ``records``, ``members()``,
    ``present()`` and ``forgotten(pid)``); ``clock``: seconds."""

    def __init__(self, app, retention_s: float, clock: Callable[[], float],
                 compact_every_s: float = 3600.0,
                 publish: Callable[[PrivacyRequest], None] = lambda req: None):
        self.app = app
        self.retention_s = retention_s
        self.clock = clock
        self.compact_every_s = compact_every_s
        self._next_compact = clock() + compact_every_s
        self.compactions = 0
        self._members: set[str] = set()
        self._left: dict[str, float] = {}       # visitor -> when they left the group
        self._answered: dict[str, PrivacyRequest] = {}    # a repeated request: same answer
        self.erased: OrderedDict[str, float] = OrderedDict()   # visitor -> when erased
        self.publish = publish                  # a privacy message of this guide's own
        self._told = 0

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

    def _erase(self, visitor: str) -> bool:
        """Everything identifying ``visitor`` goes, for good; True when there was some."""
        kb = self.app.kb
        with self.app.lock:
            held = kb.holds_identity(visitor)
            held = self.app.records.pictures.drop(visitor) > 0 or held
            held = self.app.history.drop(visitor) or held     # a returning visitor's past
            if visitor in self.app.guide.roster:
                kb.erase_profile(visitor)
            else:
                held = kb.forget_participant(visitor) > 0 or held
                self._left.pop(visitor, None)
        self.erased.pop(visitor, None)
        self.erased[visitor] = self.clock()
        while len(self.erased) > ERASED_KEPT:
            self.erased.popitem(last=False)
        return held

    def enforce(self) -> list[str]:
        """Erase again the erased visitors something brought back (an exchange with a
        guide that held them); the ones it found."""
        now = self.clock()
        while self.erased and now - next(iter(self.erased.values())) > ERASED_TTL_S:
            self.erased.popitem(last=False)
        with self.app.lock:     # what is held, met with the erased: bounded by the KB's size
            held = self.app.kb.identified() | self.app.records.pictures.visitors()
            back = sorted(held.intersection(self.erased))
        for visitor in back:
            self._erase(visitor)
            log.info("%s: %s was erased; what came back of them erased again",
                     self.app.robot, visitor)
        return back

    def met_again(self, robot: str) -> None:
        """``robot`` is heard again after a silence: tell it whom this guide erased."""
        erased = tuple(self.erased)
        for i in range(0, len(erased), MAX_ERASED):
            self._told += 1
            self.publish(PrivacyRequest("erased", f"{self.app.robot}-erased-{self._told}",
                                        self.app.robot,
                                        visitors=erased[i:i + MAX_ERASED]))

    def handle(self, req: PrivacyRequest) -> PrivacyRequest | None:
        """The answer to a request (None for answers of other robots)."""
        me = self.app.robot
        if req.kind == "erased" and req.robot != me:      # another guide's erasures
            for visitor in req.visitors:
                if visitor not in self.erased:
                    held = self._erase(visitor)
                    log.info("%s: erased %s, as %s did (%s)", me, visitor, req.robot,
                             "had data" if held else "held nothing")
            return None
        kb = self.app.kb
        if req.kind == "forget" and req.id in self._answered:
            return self._answered[req.id]
        if req.kind == "forget":
            held = self._erase(req.visitor)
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
