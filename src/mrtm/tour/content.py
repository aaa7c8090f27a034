"""A guide's live content (plain Python): the content changes it takes, applies and passes
on (``mrtm.kb.changes``). The guide plans with a change from its next stop on."""
from __future__ import annotations

import logging
import time
from typing import Callable

from mrtm.kb.changes import (HAVE_EVERY_S, ChangeError, ContentChange, ContentHave,
                             ContentLog, apply_change, check_items, version_text)

__all__ = ["GuideContent"]

log = logging.getLogger(__name__)


class GuideContent:
    """The content changes of guide ``app`` (a ``TourGuideApp``): ``handle(message)`` takes
    one heard on ``MRTM_CONTENT``, ``tick()`` says what it has every ``HAVE_EVERY_S``;
    ``publish(message)`` puts one on the bus. ``verify(change)``: why the team refuses
    it (``roster_verifier``), or None. ``path``: the file changes are kept in across
    restarts (None: only the other guides keep them). ``report(fmt, *args)`` logs each
    change applied (the node's: rospy's)."""

    def __init__(self, app, verify: Callable[[ContentChange], str | None],
                 publish: Callable[[object], None], path=None,
                 clock: Callable[[], float] = time.monotonic):
        self.app = app
        self.publish = publish
        self.clock = clock
        self.log = ContentLog(app.robot, verify, path, check=self._check)
        self._next_have = 0.0
        self.applied = 0
        self.report = log.info

    def _check(self, change: ContentChange) -> None:
        check_items(change.turtle, self.app.places, change.retire)

    def start(self) -> None:
        """Apply the changes kept in the file, then say what this guide has."""
        for change in self.log.load():
            self._apply(change)
        self.tick(force=True)

    def version(self) -> dict[str, int]:
        return dict(self.log.have().version)

    def handle(self, message) -> None:
        if isinstance(message, ContentChange):
            ready = self.log.offer(message)
            for change in ready:
                self._apply(change)
            if ready:
                self.tick(force=True)           # the others learn it has them
            return
        if not isinstance(message, ContentHave) or message.robot == self.app.robot:
            return
        for change in self.log.beyond(message):
            self.publish(change)
        if message.ask or self.log.behind(message):
            self.tick(force=True)

    def tick(self, force: bool = False) -> None:
        now = self.clock()
        if force or now >= self._next_have:
            self._next_have = now + HAVE_EVERY_S
            self.publish(self.log.have())

    def _apply(self, change: ContentChange) -> None:
        app = self.app
        try:
            with app.lock:
                described, retired = apply_change(app.kb, change, app.places)
                app.context.reload()
                app.content_changed = True
        except ChangeError as exc:        # checked when offered: only a bug brings it here
            log.error("%s: content change %s not applied: %s", app.robot, change.summary(),
                      exc)
            return
        self.applied += 1
        self.report("%s: content change %s: %d item(s) described (%s), %d retired (%s); "
                 "content now %s", app.robot, change.summary(), len(described),
                 ", ".join(sorted(described)[:5]), len(retired), ", ".join(sorted(retired)[:5]),
                 version_text(self.version()))
