"""The distributed registry: soft state built from the announces every MRTM sends.

Each robot's entry lives for the ``lease_s`` of its last accepted announce. Announces
with a sequence number not above the entry's are stale or out of order and ignored; once
an entry has expired any sequence number is accepted again (a restarted robot counts from
0). Each announce carries the fingerprint of every method the robot provides; a method
whose fingerprint differs from the local catalogue's is *drifted* and never offered from
that robot. A *compact* announce leaves the per-method fingerprints out and carries only
the catalogue fingerprint: equal to ours means no drift; different, the drift found in
that robot's last announce of the same catalogue holds, and with none every method of its
interfaces is drifted (which ones cannot be told). An MRTM announces in full at start,
every ``FULL_EVERY`` announces and in answer to a probe, compactly otherwise.
"""
from __future__ import annotations

import logging
import threading
import types
from dataclasses import dataclass, field
from typing import Mapping

from .. import catalogue

__all__ = ["Position", "Announce", "Entry", "Registry"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Position:
    """Where a robot is: a place of the building graph, its floor and x, y in metres."""
    place: str = ""
    floor: int = 0
    x: float = 0.0
    y: float = 0.0


@dataclass(frozen=True)
class Announce:
    """One robot's announce. ``available`` is False while it is allocated to a task;
    ``fingerprints`` maps ``"Escort.escort"`` to the method's fingerprint (on the team
    bus ``mrtm.wire.codec.wire_fingerprint``: catalogue signature and LCM structs)."""
    robot_id: str
    kind: str
    provides: frozenset[str]
    available: bool
    position: Position
    seq: int
    lease_s: float
    fingerprints: Mapping[str, str] = field(default_factory=dict, hash=False)
    catalogue_fingerprint: str = ""
    #: task ids it booked elsewhere and booked again on another robot (mrtm.core.bookings)
    superseded: tuple[str, ...] = ()
    #: the languages it speaks to visitors (mrtm.core.languages codes)
    languages: tuple[str, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "provides", frozenset(self.provides))
        object.__setattr__(self, "fingerprints",
                           types.MappingProxyType(dict(self.fingerprints)))
        if not self.robot_id:
            raise ValueError("announce without a robot id")
        if self.lease_s <= 0:
            raise ValueError(f"announce of {self.robot_id}: lease must be positive")


@dataclass(frozen=True)
class Entry:
    """A registry row as introspection shows it."""
    announce: Announce
    received: float
    expires: float
    mismatches: tuple[str, ...]

    @property
    def robot_id(self) -> str:
        return self.announce.robot_id

    def lease_left(self, now: float) -> float:
        return max(0.0, self.expires - now)


class Registry:
    """Thread-safe table of the live robots. ``local`` (qualname -> method fingerprint, as
    announces carry them: the bridge's are the wire fingerprints) and ``local_catalogue``
    (catalogue fingerprint, by default this process's) are what announces are compared
    against."""

    def __init__(self, local: Mapping[str, str], local_catalogue: str | None = None):
        self._local = dict(local)
        self._local_catalogue = (catalogue.catalogue_fingerprint() if local_catalogue is None
                                 else local_catalogue)
        self._entries: dict[str, Entry] = {}
        self._lock = threading.Lock()

    def update(self, announce: Announce, now: float) -> bool:
        """Take an announce; False when it was stale or out of order and ignored."""
        with self._lock:
            old = self._entries.get(announce.robot_id)
            if old is not None and now < old.expires and announce.seq <= old.announce.seq:
                return False
            drift = self._drift(announce, old)
            if drift and (old is None or old.mismatches != drift):
                log.warning("robot %s was built from a different catalogue; not calling %s",
                            announce.robot_id, ", ".join(drift))
            if old is None:
                log.info("robot %s joined (%s)", announce.robot_id, announce.kind)
            self._entries[announce.robot_id] = Entry(announce, now, now + announce.lease_s,
                                                     drift)
            return True

    def expire(self, now: float) -> list[str]:
        """Drop the robots silent past their lease; their ids, sorted."""
        with self._lock:
            gone = sorted(r for r, e in self._entries.items() if now >= e.expires)
            for robot in gone:
                del self._entries[robot]
        for robot in gone:
            log.info("robot %s left: silent past its lease", robot)
        return gone

    def remove(self, robot_id: str) -> bool:
        """Forget a robot at once (e.g. it announced that it is leaving)."""
        with self._lock:
            return self._entries.pop(robot_id, None) is not None

    def entries(self, now: float) -> list[Entry]:
        """The live entries, by robot id."""
        with self._lock:
            return sorted((e for e in self._entries.values() if now < e.expires),
                          key=lambda e: e.robot_id)

    def get(self, robot_id: str, now: float) -> Entry | None:
        with self._lock:
            e = self._entries.get(robot_id)
        return e if e is not None and now < e.expires else None

    def lease_left(self, robot_id: str, now: float) -> float:
        """Seconds until the robot expires; 0 when it is not in the table."""
        e = self.get(robot_id, now)
        return 0.0 if e is None else e.lease_left(now)

    def providers_of(self, interface: str, method: str, now: float) -> list[Announce]:
        """Live robots providing ``interface.method`` with a matching fingerprint, by id."""
        qualname = f"{interface}.{method}"
        return [e.announce for e in self.entries(now)
                if interface in e.announce.provides and qualname not in e.mismatches]

    def mismatches(self, robot_id: str) -> list[str]:
        """Qualnames the robot offers whose fingerprint differs from the local catalogue."""
        with self._lock:
            e = self._entries.get(robot_id)
        return [] if e is None else list(e.mismatches)

    def _drift(self, announce: Announce, old: Entry | None = None) -> tuple[str, ...]:
        theirs = announce.fingerprints
        if not theirs and announce.catalogue_fingerprint == self._local_catalogue:
            return ()
        if not theirs and old is not None and \
                old.announce.catalogue_fingerprint == announce.catalogue_fingerprint:
            # compact, of the catalogue it announced before: what that showed still holds
            return old.mismatches
        drift = set()
        for qualname, fp in self._local.items():
            if qualname.split(".", 1)[0] in announce.provides and theirs.get(qualname) != fp:
                drift.add(qualname)
        for qualname, fp in theirs.items():
            if qualname.split(".", 1)[0] in announce.provides and self._local.get(qualname) != fp:
                drift.add(qualname)
        return tuple(sorted(drift))
