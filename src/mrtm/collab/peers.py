"""The other guides as one guide sees them: incarnations, leases, deaths and who re-homes.

Per peer robot: its latest incarnation, when it was last heard, the incarnations held dead
(*fenced*: nothing they send is taken in again), how far each side has taken in the other's
ledger (versions), and the deaths it has announced. A death is *flushed* once every live
peer has announced it too (a peer announces a death only after fencing it, in a beat that
carries what it knows): then no live guide takes anything from the dead incarnation again,
and this guide knows all that any of them knew of it.

``successor(robot)`` is the live guide that re-homes a dead robot's participants: the first
live robot after it in the ring of robot ids (mrtm.core.ring), a robot's own newer
incarnation only when no other guide is live. Guides that know one another and agree on who
is live compute the same one.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from mrtm.core import ring

__all__ = ["Peer", "Peers"]

Inc = tuple[str, int]        # (robot, incarnation)


@dataclass
class Peer:
    inc: int                # 0: met (mrtm.collab.protocol.Guide.meet), not heard yet
    heard: float
    dead: set = field(default_factory=set)       # fenced incarnations of this robot
    acked: int = 0          # the version of our ledger its incarnation ``inc`` took in
    got: int = 0            # the version of its ledger (incarnation ``inc``) we took in
    deaths: set = field(default_factory=set)     # incarnations it announced dead, ever
    announcing: frozenset = frozenset()          # ... in its latest beat

    @property
    def alive(self) -> bool:
        return self.inc not in self.dead


class Peers:
    """The peers of guide ``me`` (its own incarnation ``inc``)."""

    def __init__(self, me: str, inc: int):
        self.me, self.inc = me, inc
        self._peers: dict[str, Peer] = {}
        self.fenced: dict[Inc, float] = {}       # dead incarnations still announced -> when

    def __contains__(self, robot: str) -> bool:
        return robot in self._peers

    def get(self, robot: str) -> Peer | None:
        return self._peers.get(robot)

    def items(self):
        return list(self._peers.items())

    def live(self):
        """(robot, Peer) of every peer whose latest incarnation is not held dead."""
        return [(r, p) for r, p in self._peers.items() if p.alive]

    def add(self, robot: str, inc: int, now: float) -> Peer:
        peer = self._peers[robot] = Peer(inc, now)
        return peer

    def drop(self, robot: str) -> None:
        """Forget a robot met but never heard (incarnation 0)."""
        self._peers.pop(robot, None)

    def is_dead(self, robot: str, inc: int) -> bool:
        """Held dead: fenced, or superseded by a newer incarnation (also our own older
        ones). An incarnation never heard of is not dead."""
        if robot == self.me:
            return inc < self.inc
        peer = self._peers.get(robot)
        return peer is not None and (inc in peer.dead or inc < peer.inc)

    def fence(self, robot: str, inc: int, now: float) -> None:
        self.fenced.setdefault((robot, inc), now)
        if robot == self.me:
            return                  # an older incarnation of ours: announced, no peer
        peer = self._peers.get(robot)
        if peer is None:
            peer = self._peers[robot] = Peer(inc, now)
        peer.dead.add(inc)

    def revive(self, robot: str, inc: int) -> None:
        """Heard again after a partition longer than the lease: alive after all."""
        self._peers[robot].dead.discard(inc)
        self.fenced.pop((robot, inc), None)

    def acked_death(self, robot: str, peer: Peer, dead: Inc) -> bool:
        """Has this peer announced ``dead`` (its own older incarnations count)?"""
        return dead in peer.deaths or (dead[0] == robot and dead[1] < peer.inc)

    def flushed(self, dead: Inc) -> bool:
        return all(self.acked_death(r, p, dead) for r, p in self.live())

    def all_flushed(self) -> bool:
        return all(self.flushed(d) for d in self.fenced)

    def announced(self) -> tuple[Inc, ...]:
        """The deaths this guide's beats announce: those not yet flushed, and those a live
        peer still announces (it may wait for our word)."""
        wanted = {d for d in self.fenced if not self.flushed(d)}
        for _, p in self.live():
            wanted |= {d for d in p.announcing if self.is_dead(*d)}
        return tuple(sorted(wanted))

    def retire(self) -> None:
        """Forget the flushed deaths no live peer announces any more."""
        still = {d for _, p in self.live() for d in p.announcing}
        for d in [d for d in self.fenced if d not in still and self.flushed(d)]:
            del self.fenced[d]

    def successor(self, robot: str) -> str:
        """The live guide that re-homes what ``robot``'s dead incarnation held."""
        others = ring.after({self.me} | {r for r, _ in self.live()}, robot)
        # none: ``robot`` is this guide and no peer is live (this guide is always live)
        return others[0] if others else robot
