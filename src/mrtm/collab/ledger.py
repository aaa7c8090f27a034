"""What a guide knows of who holds every participant: one *key* per participant.

A key is ``(epoch, holder, holder_inc)``: the participant belongs to guide incarnation
``holder#holder_inc`` at ownership ``epoch`` (holder ``""``, incarnation 0: it left the tour
at that epoch). Keys are ordered as tuples: the higher epoch is the newer fact, and two
facts at one epoch (only a partition longer than the lease makes them) are ordered by the
holder's id, so every guide resolves such a race alike.

Every change of a key bumps the ledger's ``version``; ``since(v)`` is what changed after
version ``v``. Beats carry those entries to each peer until the peer acknowledges the version
(``mrtm.collab.protocol``), so what one guide knows reaches every other.
"""
from __future__ import annotations

__all__ = ["Key", "LEFT", "Ledger"]

Key = tuple[int, str, int]
LEFT = ("", 0)          # holder and incarnation of a participant that left the tour


class Ledger:
    """Participant id -> the highest key known, with the version each last changed at."""

    def __init__(self):
        self._keys: dict[str, Key] = {}
        self._changed: dict[str, int] = {}
        self.version = 0

    def __contains__(self, pid: str) -> bool:
        return pid in self._keys

    def __len__(self) -> int:
        return len(self._keys)

    def get(self, pid: str) -> Key | None:
        return self._keys.get(pid)

    def items(self):
        """(participant id, key) pairs, a copy sorted by id."""
        return sorted(self._keys.items())

    def changed(self, pid: str) -> int:
        """The version at which ``pid``'s key last changed (0: unknown)."""
        return self._changed.get(pid, 0)

    def learn(self, pid: str, key: Key) -> bool:
        """Take in ``key`` if it is above the one known; True if it was."""
        old = self._keys.get(pid)
        if old is not None and key <= old:
            return False
        self.version += 1
        self._keys[pid] = key
        self._changed[pid] = self.version
        return True

    def since(self, version: int) -> tuple[tuple[str, int, str, int], ...]:
        """The entries ``(pid, epoch, holder, holder_inc)`` changed after ``version``."""
        return tuple((pid, *self._keys[pid]) for pid, v in sorted(self._changed.items())
                     if v > version)

    def forget(self, pid: str) -> None:
        self._keys.pop(pid, None)
        self._changed.pop(pid, None)
