"""The knowledge base as the exchange protocol's ContextProvider."""
from __future__ import annotations

from collections import deque

from mrtm.collab.matching import GuideView
from mrtm.kb import KnowledgeBase
from mrtm.kb.errors import KbError

__all__ = ["KbContext", "DELTA_BYTES"]

#: Tour records in one delta stop at about this size (the team bus carries at most 64 KB
#: a message, mrtm.bus.signing.MAX_PAYLOAD): a newcomer catches up over a few exchanges.
DELTA_BYTES = 32 * 1024
#: How many of the latest deltas' sizes ``KbContext.deltas_sent`` keeps.
DELTAS_KEPT = 50


class KbContext:
    """Deltas out of and into ``kb``; matching views read from it (``hasKnowledge``
    inferred from the tours each robot gave or heard of).

    A delta carries the sender's version vector (``mrtm.kb.delta``), so each guide knows
    what the other has from the last delta it got from it and from what it sent it: only
    tour records beyond that travel (``records_sent`` counts them). The messages carry no
    vector of the asking guide, so a record that reached the peer by a third guide since
    its last delta may travel again (the peer drops it unread); with two guides it never
    does."""

    def __init__(self, kb: KnowledgeBase):
        self.kb = kb
        self.contents = {c.id: c for c in kb.contents()}
        self.bytes_sent = 0
        self.bytes_received = 0
        self.records_sent = 0
        self.deltas_sent: deque[int] = deque(maxlen=DELTAS_KEPT)   # sizes of the latest
        self.deltas_count = 0

    def reload(self) -> None:
        """Read the content items again (after a content change)."""
        self.contents = {c.id: c for c in self.kb.contents()}

    def export(self, peer: str, participants: tuple[str, ...]) -> bytes:
        data = self.kb.export_delta(peer, participants, max_bytes=DELTA_BYTES)
        self.bytes_sent += len(data)
        self.records_sent += data.count(b"\nT ")
        self.deltas_sent.append(len(data))
        self.deltas_count += 1
        return data

    def import_(self, peer: str, data: bytes) -> None:
        self.bytes_received += len(data)
        if data:
            self.kb.import_delta(data)

    def view(self, robot: str, members: tuple[str, ...]) -> GuideView:
        try:
            topics = self.kb.robot(robot).topics
        except KbError:          # a peer whose profile has not reached us yet
            topics = frozenset()
        return GuideView(robot, topics,
                         tuple(self.kb.participant(p) for p in members),
                         self.kb.covered(robot), self.kb.languages(robot))
