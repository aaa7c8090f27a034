"""A guide's group as ownership records: the state the exchange protocol changes.

Each participant a guide has held has one record ``(epoch, holder, holder_inc, state)``:

* ``HELD``: in this guide's group; the holder is this guide.
* ``GIVEN``: this guide committed the hand-over to ``holder`` (a peer incarnation) at
  ``epoch`` and no longer guides the participant; the record stays as a tombstone.

Only :class:`mrtm.collab.protocol.Guide` changes a roster (the ``_`` methods); everything
else reads it. See the protocol module for what the records mean together.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

__all__ = ["HELD", "GIVEN", "LEFT", "Record", "Roster"]

log = logging.getLogger(__name__)

HELD = "held"
GIVEN = "given"
LEFT = "left"       # the participant left the tour (dismissed by this guide)


@dataclass(frozen=True)
class Record:
    """Ownership of one participant as this guide knows it."""
    epoch: int
    holder: str
    holder_inc: int
    state: str


class Roster:
    """The participants of one guide incarnation, with the tombstones of those it gave."""

    def __init__(self, robot: str, incarnation: int):
        self.robot = robot
        self.incarnation = incarnation
        self._records: dict[str, Record] = {}

    def members(self) -> tuple[str, ...]:
        """Ids of the participants in this guide's group, sorted."""
        return tuple(sorted(p for p, r in self._records.items() if r.state == HELD))

    def holdings(self) -> tuple[tuple[str, int], ...]:
        """``(id, epoch)`` of each member, sorted by id."""
        return tuple((p, self._records[p].epoch) for p in self.members())

    def __contains__(self, pid: str) -> bool:
        rec = self._records.get(pid)
        return rec is not None and rec.state == HELD

    def __len__(self) -> int:
        return len(self.members())

    def record(self, pid: str) -> Record | None:
        return self._records.get(pid)

    def records(self) -> dict[str, Record]:
        """A copy of every record, members and tombstones."""
        return dict(self._records)

    def epoch(self, pid: str) -> int:
        rec = self._records.get(pid)
        return rec.epoch if rec else 0

    def _hold(self, pid: str, epoch: int) -> None:
        log.debug("%s holds %s at epoch %d", self.robot, pid, epoch)
        self._records[pid] = Record(epoch, self.robot, self.incarnation, HELD)

    def _leave(self, pid: str, epoch: int) -> None:
        log.debug("%s: %s left the tour at epoch %d", self.robot, pid, epoch)
        self._records[pid] = Record(epoch, "", 0, LEFT)

    def _forget(self, pid: str) -> None:
        self._records.pop(pid, None)

    def _give(self, pid: str, epoch: int, to: str, to_inc: int) -> None:
        log.debug("%s gave %s to %s#%d at epoch %d", self.robot, pid, to, to_inc, epoch)
        self._records[pid] = Record(epoch, to, to_inc, GIVEN)
