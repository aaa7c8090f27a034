"""The ring of robot ids: who takes over a dead robot's work.

The robots after ``robot`` in string order, wrapping round (``"cobot2"`` is followed by
``"cobot3"``, then ``"cobot1"``). The first live one re-homes a dead guide's participants
(mrtm.collab.peers) and is asked first when a booking of the dead robot is made again
(mrtm.bridge.keeper), so a re-booked tour and its re-homed group meet on the same CoBot.
"""
from __future__ import annotations

from typing import Iterable

__all__ = ["after"]


def after(robots: Iterable[str], robot: str) -> list[str]:
    """``robots`` other than ``robot``, in ring order from the one after it."""
    others = sorted(set(robots) - {robot})
    return [r for r in others if r > robot] + [r for r in others if r < robot]
