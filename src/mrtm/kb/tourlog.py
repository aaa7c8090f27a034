"""Where each tour record comes from, and what each robot has: version vectors.

Every record a knowledge base ships (a tour, or an *amendment*: participants a known tour
gained later, e.g. by SWRL rule 1) has an **origin**, the name of the knowledge base that
made it (one per run of a robot, so a restarted robot starts a fresh sequence), and that
origin's **sequence number**. A robot that has record n of an origin has every record of
that origin up to n it will ever need (exports send ranges in order; what the sender
compacted away is summarised, not shipped). So what a robot has is a version vector,
origin -> highest sequence, and the state kept per peer is one vector: O(robots), not
O(tours). ``hasTourKnowledge(peer, tour)`` holds when the peer's vector reaches the
tour's sequence (:meth:`TourLog.knows`); the knowledge base answers it in SPARQL from
here (``mrtm.kb.store``).
"""
from __future__ import annotations

import bisect
from collections.abc import Iterator, Mapping

from rdflib import URIRef

from mrtm.kb.vocab import GT

__all__ = ["TourLog", "Entry"]

Entry = tuple[URIRef, tuple]
"""A record: (tour, participants) where participants is () for the tour itself (it goes
with all its participants as they are then) or the ones an amendment added."""


class _Origin:
    __slots__ = ("entries", "seqs", "dirty")

    def __init__(self):
        self.entries: dict[int, Entry] = {}
        self.seqs: list[int] = []
        self.dirty = False

    def add(self, seq: int, entry: Entry) -> None:
        self.entries[seq] = entry
        if not self.dirty:
            if not self.seqs or seq > self.seqs[-1]:
                self.seqs.append(seq)
            else:
                self.dirty = True

    def after(self, seq: int) -> Iterator[tuple[int, Entry]]:
        if self.dirty:
            self.seqs = sorted(self.entries)
            self.dirty = False
        for n in self.seqs[bisect.bisect_right(self.seqs, seq):]:
            yield n, self.entries[n]

    def drop(self, seq: int) -> None:
        if self.entries.pop(seq, None) is not None:
            self.dirty = True


class TourLog:
    """Records by (origin, sequence), this knowledge base's own vector and its peers'."""

    def __init__(self, origin: str):
        self.origin = origin
        self.key: dict[URIRef, tuple[str, int]] = {}        # tour -> its own record
        self._amends: dict[URIRef, list[tuple[str, int]]] = {}
        self._origins: dict[str, _Origin] = {}
        self.have: dict[str, int] = {}                        # this KB's version vector
        self.peers: dict[URIRef, dict[str, int]] = {}         # robot -> its vector, as known
        self.version = 0                                      # bumped when `have` grows
        self.told: dict[URIRef, int] = {}                     # peer -> version it knows

    # -- records -----------------------------------------------------------------
    def _put(self, origin: str, seq: int, entry: Entry) -> None:
        self._origins.setdefault(origin, _Origin()).add(seq, entry)
        self.grow(origin, seq)

    def grow(self, origin: str, seq: int) -> None:
        """This KB has everything of ``origin`` up to ``seq``."""
        if seq > self.have.get(origin, 0):
            self.have[origin] = seq
            self.version += 1

    def next_seq(self) -> int:
        return self.have.get(self.origin, 0) + 1

    def add_tour(self, tour: URIRef, origin: str | None = None, seq: int | None = None) -> None:
        """Register a new tour (made here when origin is None)."""
        if origin is None:
            origin, seq = self.origin, self.next_seq()
        self.key[tour] = (origin, seq)
        self._put(origin, seq, (tour, ()))

    def add_amendment(self, tour: URIRef, people: tuple, origin: str | None = None,
                      seq: int | None = None) -> None:
        """Register participants that ``tour`` gained (made here when origin is None)."""
        if origin is None:
            origin, seq = self.origin, self.next_seq()
        self._amends.setdefault(tour, []).append((origin, seq))
        self._put(origin, seq, (tour, tuple(people)))

    def drop_tour(self, tour: URIRef) -> None:
        """Forget a tour and its amendments (the vectors keep their sequences)."""
        keys = self._amends.pop(tour, [])
        own = self.key.pop(tour, None)
        if own is not None:
            keys.append(own)
        for origin, seq in keys:
            self._origins[origin].drop(seq)

    def has(self, origin: str, seq: int) -> bool:
        return seq <= self.have.get(origin, 0)

    def after(self, vector: Mapping[str, int]) -> Iterator[tuple[str, int, Entry]]:
        """Records this KB holds beyond ``vector``, origin by origin, in sequence order."""
        for origin in sorted(self._origins):
            if self.have.get(origin, 0) <= vector.get(origin, 0):
                continue
            for seq, entry in self._origins[origin].after(vector.get(origin, 0)):
                yield origin, seq, entry

    def __len__(self) -> int:
        return len(self.key)

    # -- peers ---------------------------------------------------------------------
    def learn(self, peer: URIRef, vector: Mapping[str, int]) -> None:
        """``peer`` has (at least) ``vector``."""
        known = self.peers.setdefault(peer, {})
        for origin, seq in vector.items():
            if seq > known.get(origin, 0):
                known[origin] = seq

    def knows(self, peer: URIRef, tour: URIRef) -> bool:
        """hasTourKnowledge(peer, tour) as the vectors say."""
        key = self.key.get(tour)
        return key is not None and key[1] <= self.peers.get(peer, {}).get(key[0], 0)

    def known_tours(self, peer: URIRef) -> Iterator[URIRef]:
        """The tours held here that ``peer`` has, by the vectors."""
        vector = self.peers.get(peer, {})
        for origin, top in vector.items():
            rec = self._origins.get(origin)
            if rec is None:
                continue
            for seq, (tour, people) in rec.after(0):
                if seq > top:
                    break
                if not people:
                    yield tour

    def covers(self, vector: Mapping[str, int]) -> bool:
        """True when ``vector`` reaches this KB's own in every origin."""
        return all(vector.get(o, 0) >= n for o, n in self.have.items())

    def match(self, s=None, p=None, o=None):
        """``hasTourKnowledge`` of the peers matching a pattern (an SPARQL provider)."""
        if p is not None and p != GT.hasTourKnowledge:
            return
        for peer in ((s,) if s is not None else tuple(self.peers)):
            if peer not in self.peers:
                continue
            if o is not None:
                if self.knows(peer, o):
                    yield (peer, GT.hasTourKnowledge, o)
            else:
                for t in self.known_tours(peer):
                    yield (peer, GT.hasTourKnowledge, t)
