"""What returning visitors heard, kept by every guide (plain Python).

A visitor with a return code (pseudonym ``r-...``, ``mrtm.security.returncodes``) chose
to be remembered. Every guide keeps which items they heard, and from which guide: from its
own tours, and from every item told that it hears on the team bus (``MRTM_GUIDE_RECORD``).
It never keeps who they are. What it keeps lasts ``retention_s`` after the visitor was last
heard, for at most ``max_visitors`` of them (the longest unheard go first) and
``MAX_ITEMS`` items each. A guide that registers one seeds what they know with it
(``TourGuideApp.register``), so nothing is told twice; erasure drops them (``drop``). A
guide that was down while the visitor toured has not heard those items: a returning
visitor's guide knows what the guides up at the time heard.
"""
from __future__ import annotations

from array import array
from collections import OrderedDict

from mrtm.security.returncodes import is_returning

__all__ = ["ReturnHistory", "RETENTION_S", "MAX_VISITORS", "MAX_ITEMS"]

#: How long a returning visitor's history is kept after they were last heard (90 days).
RETENTION_S = 90 * 24 * 3600.0
#: Returning visitors a guide keeps the history of (a month of twenty guides' tours is
#: well under this; the longest unheard go first).
MAX_VISITORS = 20_000
#: Items kept a visitor (more than a building tells one visitor over many visits).
MAX_ITEMS = 2_000


class ReturnHistory:
    """Returning visitor -> the (content id, guide) pairs they heard, with when they were
    last heard. Compact: each distinct pair is numbered once, a visitor keeps an array of
    2-byte numbers: a month of 20 guides, 6,000 visitors of 200 items each, in 14.4 MB
    (mrtm.benchmarks.returning; 61.6 MB as a mapping of mappings)."""

    def __init__(self, retention_s: float = RETENTION_S, max_visitors: int = MAX_VISITORS):
        self.retention_s = retention_s
        self.max_visitors = max_visitors
        self._heard: OrderedDict[str, tuple[float, array]] = OrderedDict()
        self._number: dict[tuple[str, str], int] = {}
        self._pairs: list[tuple[str, str]] = []

    def _pair(self, content: str, guide: str) -> int | None:
        n = self._number.get((content, guide))
        if n is None:
            if len(self._pairs) >= 65536:   # more pairs than 2 bytes number: not kept
                return None
            n = self._number[(content, guide)] = len(self._pairs)
            self._pairs.append((content, guide))
        return n

    def heard(self, members, content: str, guide: str, now: float) -> None:
        """``guide`` told ``content`` to ``members``: the returning ones are noted."""
        for pid in members:
            if not is_returning(pid):
                continue
            _, items = self._heard.pop(pid, (now, None))
            items = items if items is not None else array("H")
            n = self._pair(content, guide)
            # the same item told again by its guide is kept once (a search in C); told by
            # another guide, it is kept again and read back once (``of``)
            if n is not None and len(items) < MAX_ITEMS and n not in items:
                items.append(n)
            self._heard[pid] = (now, items)
        while len(self._heard) > self.max_visitors:
            self._heard.popitem(last=False)

    def of(self, pid: str, now: float) -> dict[str, str]:
        """What ``pid`` heard, content id -> the guide that told it ({} when nothing is
        kept, or it is older than the retention)."""
        self.expire(now)
        entry = self._heard.get(pid)
        told: dict[str, str] = {}
        for i in entry[1] if entry else ():
            content, guide = self._pairs[i]
            told.setdefault(content, guide)          # its first teller
        return told

    def expire(self, now: float) -> int:
        """Drop the visitors unheard for longer than the retention; how many went."""
        gone = 0
        while self._heard:
            pid, (last, _) = next(iter(self._heard.items()))
            if now - last <= self.retention_s:
                break
            del self._heard[pid]
            gone += 1
        return gone

    def drop(self, pid: str) -> bool:
        """Forget ``pid`` (erasure); whether anything was kept."""
        return self._heard.pop(pid, None) is not None

    def __len__(self) -> int:
        return len(self._heard)

    def __contains__(self, pid: object) -> bool:
        return pid in self._heard
