"""One rule for a call's deadline, on every hop.

A call has one absolute deadline (seconds on the robot's clock, epoch time on a real team),
set by its first caller: now plus the method's deadline (the catalogue's, or the caller's
config's ``deadlines``). It travels as that absolute time, never turned into a relative
timeout and back: in the LCM call header (``deadline_utime``), in the ``deadline`` field of
every ROS request of the catalogue.

Each hop that hands the call on (a process to another: an app to its MRTM, an MRTM to
another robot's, an MRTM to its behaviour node, the behaviours to the tour guide) gives the
next one ``next_hop(deadline)``, its own deadline less ``HOP_MARGIN_S``, and waits for it no
longer than that: its answer, an error or a Timeout included, then has the margin to travel
back before its own caller's deadline.
"""
from __future__ import annotations

__all__ = ["HOP_MARGIN_S", "next_hop", "left", "of_call"]

#: What a hop keeps back from its deadline for its answer to travel back.
HOP_MARGIN_S = 0.05


def next_hop(deadline: float) -> float:
    """The deadline of the next hop of a call whose deadline here is ``deadline``."""
    return deadline - HOP_MARGIN_S


def left(deadline: float, now: float) -> float:
    """Seconds left to ``deadline`` at ``now`` (never negative)."""
    return max(0.0, deadline - now)


def of_call(now: float, seconds: float, deadline: float | None = None) -> float:
    """The deadline of a call: the caller's ``deadline`` if it gave one, else ``now`` plus
    the method's ``seconds``."""
    return deadline if deadline is not None else now + seconds
