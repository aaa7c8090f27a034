"""A guide's visitors' data, kept only as long as it may be (plain Python).

* Retention: a visitor who left this guide's group (their tour over, or moved to another
  guide) is forgotten ``retention_s`` later: every fact naming them leaves the knowledge
  base (``KnowledgeBase.forget_participant``).
* Erasure on request (``forget``, from any robot's ``mrtm-team forget``): at once; a visitor
  still touring keeps their interests and what they heard (the tour goes on), everything
  identifying goes (``erase_profile``). The answer says whether there was anything.
* ``who``: the visitors this guide holds identifying data of.
Coverage figures are aggregates of what visitors heard, so erasure leaves them as they are.
"""
from __future__ import annotations

import logging
from typing import Callable

from mrtm.collab.status import PrivacyRequest

__all__ = ["VisitorData"]

log = logging.getLogger(__name__)


class VisitorData:
    """``app``: the guide (its ``kb``, ``lock`` and ``members()``); ``clock``: seconds."""

    def __init__(self, app, retention_s: float, clock: Callable[[], float]):
        self.app = app
        self.retention_s = retention_s
        self.clock = clock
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
            log.info("%s: forgot %s, %.0f s after their tour here ended", self.app.robot,
                     pid, self.retention_s)
        return due

    def handle(self, req: PrivacyRequest) -> PrivacyRequest | None:
        """The answer to a request (None for answers of other robots)."""
        kb, me = self.app.kb, self.app.robot
        if req.kind == "forget" and req.id in self._answered:
            return self._answered[req.id]
        if req.kind == "forget":
            with self.app.lock:
                held = kb.holds_identity(req.visitor)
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
