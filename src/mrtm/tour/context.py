"""The knowledge base as the exchange protocol's ContextProvider."""
from __future__ import annotations

from mrtm.collab.matching import GuideView
from mrtm.kb import KnowledgeBase
from mrtm.kb.errors import KbError

__all__ = ["KbContext"]


class KbContext:
    """Deltas out of and into ``kb``; matching views read from it (``hasKnowledge``
    inferred from the tours each robot gave or heard of)."""

    def __init__(self, kb: KnowledgeBase):
        self.kb = kb
        self.contents = {c.id: c for c in kb.contents()}
        self.bytes_sent = 0
        self.bytes_received = 0
        self.deltas_sent: list[int] = []

    def export(self, peer: str, participants: tuple[str, ...]) -> bytes:
        data = self.kb.export_delta(peer, participants)
        self.bytes_sent += len(data)
        self.deltas_sent.append(len(data))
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
                         tuple(self.kb.participant(p) for p in members))
