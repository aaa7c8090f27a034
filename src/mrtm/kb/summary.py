"""Bounded knowledge: compaction into participant summaries, and forgetting a participant.

A knowledge base holds the tours planning and exchange need: those of participants still
in the building, or newer than a window. :func:`compact` removes the rest and keeps, for
each participant whose tours all went, a :class:`Summary`: what they know (one bit per
content item), their asserted profile facts and when they were last seen. A summarised
participant leaves the engine; ``knowledge()``, ``participant()`` and SPARQL (through
:meth:`Summaries.match`) still answer for them, and the first update that names them again
(a new visit, a tour, a delta) restores them as asserted facts. A summary older than a
retention date is dropped: nothing is left of that participant. :func:`forget` erases one
participant at once (the same path, for erasure on request).
"""
from __future__ import annotations

import logging
import time
from datetime import datetime, timezone

from rdflib import BNode, Literal, URIRef

from mrtm.kb import heap
from mrtm.kb.errors import KbError
from mrtm.kb.vocab import GT, RDF

log = logging.getLogger(__name__)

__all__ = ["Summary", "Summaries", "compact", "forget"]


class Summary:
    """What a participant knew when summarised, their profile, when they were last seen."""

    __slots__ = ("knowledge", "profile", "last_seen")

    def __init__(self, knowledge: int, profile: tuple, last_seen: datetime | None):
        self.knowledge = knowledge          # bit i set: knows content item i
        self.profile = profile              # asserted (predicate, object) pairs
        self.last_seen = last_seen


class Summaries:
    """The summarised participants of one knowledge base (an SPARQL provider too)."""

    def __init__(self):
        self.dormant: dict[URIRef, Summary] = {}
        self._bit: dict[URIRef, int] = {}
        self._items: list[URIRef] = []

    def __contains__(self, user) -> bool:
        return user in self.dormant

    def __len__(self) -> int:
        return len(self.dormant)

    def put(self, user: URIRef, knowledge, profile, last_seen) -> None:
        mask = 0
        for c in knowledge:
            bit = self._bit.get(c)
            if bit is None:
                bit = self._bit[c] = len(self._items)
                self._items.append(c)
            mask |= 1 << bit
        self.dormant[user] = Summary(mask, tuple(profile), last_seen)

    def knowledge(self, user) -> list[URIRef]:
        """Content items a summarised participant knows ([] for anyone else)."""
        s = self.dormant.get(user)
        if s is None:
            return []
        mask, items = s.knowledge, self._items
        return [items[i] for i in range(mask.bit_length()) if mask >> i & 1]

    def facts(self, user) -> list[tuple]:
        """The participant's summary as triples: profile and hasKnowledge."""
        s = self.dormant.get(user)
        if s is None:
            return []
        return [(user, p, o) for p, o in s.profile] + \
            [(user, GT.hasKnowledge, c) for c in self.knowledge(user)]

    def restore(self, user) -> list[tuple]:
        """Take a participant out of the summaries: the triples to assert again."""
        triples = self.facts(user)
        self.dormant.pop(user, None)
        return triples

    def match(self, s=None, p=None, o=None):
        """Summary facts matching a pattern (None matches anything)."""
        users = (s,) if s is not None else tuple(self.dormant)
        for u in users:
            if u not in self.dormant:
                continue
            if p == GT.hasKnowledge and o is not None:
                bit = self._bit.get(o)
                if bit is not None and self.dormant[u].knowledge >> bit & 1:
                    yield (u, p, o)
                continue
            for t in self.facts(u):
                if (p is None or t[1] == p) and (o is None or t[2] == o):
                    yield t


def _when(value) -> datetime | None:
    """A timestamp (xsd:dateTime literal, ISO text or datetime) as naive UTC, or None."""
    if value is None:
        return None
    if isinstance(value, Literal):
        value = value.toPython()
    if isinstance(value, str):
        try:
            value = datetime.fromisoformat(value)
        except ValueError:
            return None
    if not isinstance(value, datetime):
        return None
    if value.tzinfo is not None:
        value = value.astimezone(timezone.utc).replace(tzinfo=None)
    return value


def _mentions(kb, term) -> list[tuple]:
    """Asserted facts with ``term`` as subject or object."""
    asserted = kb.engine.asserted
    out = [t for t in kb.engine.match(term) if t in asserted]
    out += [t for t in kb.engine.match(None, None, term) if t in asserted and t[0] != term]
    return out


def _drop_sent(kb, users) -> None:
    for subjects in kb.sent.values():
        for u in users:
            subjects.pop(u, None)


def compact(kb, before, present=(), forget_before=None, freeze_heap: bool = True) -> dict:
    """Remove the tours older than ``before`` whose participants all left, summarising
    those participants; drop summaries last seen before ``forget_before``.

    ``present`` are the ids of the participants still in the building (any robot's
    group; ``hasParticipant`` members count too). A participant is summarised when it is
    not present and every tour it took part in is older than ``before`` and goes; a tour
    goes when it is older than ``before`` and every one of its participants is summarised.
    Tours without a timestamp stay. With ``freeze_heap`` the whole heap is collected and
    then frozen (``mrtm.kb.heap.settle``), so later collections, and the pauses they
    cause, only look at what is new.
    """
    started = time.perf_counter()
    limit = _when(before)
    if limit is None:
        raise KbError(f"compact: before={before!r} is not a date and time")
    engine = kb.engine
    here = {kb.iri(p) for p in present}
    for robot in engine.subjects(RDF.type, GT.MobileRobot):
        here |= engine.objects(robot, GT.hasParticipant)
    tours_of: dict[URIRef, list[URIRef]] = {}
    last: dict[URIRef, datetime] = {}
    old: set[URIRef] = set()
    people: dict[URIRef, frozenset] = {}
    for t in list(kb.tours_log.key):
        stamp = _when(kb._obj(t, GT.timestamp))
        people[t] = frozenset(engine.objects(t, GT.hasTourParticipant))
        if stamp is not None and stamp < limit:
            old.add(t)
        for u in people[t]:
            tours_of.setdefault(u, []).append(t)
            if stamp is not None and (u not in last or stamp > last[u]):
                last[u] = stamp
    users = {u for u in engine.subjects(RDF.type, GT.User) if isinstance(u, URIRef)}
    gone = {u for u in users | set(tours_of) if u not in here
            and all(t in old for t in tours_of.get(u, ()))}
    while True:
        kept = {t for u in gone for t in tours_of.get(u, ()) if not people[t] <= gone}
        stay = {u for u in gone if any(t in kept for t in tours_of.get(u, ()))}
        if not stay:
            break
        gone -= stay
    removed = [t for t in old if people[t] <= gone]
    summaries = []
    for u in gone:
        profile = [(p, o) for _, p, o in engine.match(u) if (u, p, o) in engine.asserted
                   and p != GT.hasKnowledge and not isinstance(o, BNode)]
        summaries.append((u, list(engine.objects(u, GT.hasKnowledge)), profile,
                          last.get(u, limit)))
    triples = set()
    for term in removed + sorted(gone, key=str):
        triples.update(_mentions(kb, term))
    kb.remove(triples, gone_terms=set(removed) | gone)
    engine.recanon()
    kb.forget_ids()
    for u, knowledge, profile, seen in summaries:
        kb.summaries.put(u, knowledge, profile, seen)
    _drop_sent(kb, gone)
    forgotten = 0
    horizon = _when(forget_before)
    if horizon is not None:
        expired = [u for u, s in kb.summaries.dormant.items()
                   if s.last_seen is not None and s.last_seen < horizon]
        for u in expired:
            del kb.summaries.dormant[u]
        forgotten = len(expired)
    if freeze_heap:
        heap.settle(full=True)
    report = {"tours_removed": len(removed), "tours_kept": len(kb.tours_log),
              "participants_summarised": len(gone), "summaries": len(kb.summaries),
              "summaries_forgotten": forgotten,
              "ms": round((time.perf_counter() - started) * 1000.0, 1)}
    log.debug("compacted: %s", report)
    return report


def forget(kb, participant: str) -> int:
    """Erase one participant: every fact naming it, its summary and what was sent of it.
    Returns the number of facts that left the closure (tours stay, without it)."""
    u = kb.iri(participant)
    kb.summaries.dormant.pop(u, None)
    gone = kb.remove(_mentions(kb, u), gone_terms={u})
    _drop_sent(kb, (u,))
    return len(gone)
