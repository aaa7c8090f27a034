"""A simulated network of guides for the protocol tests: every message is held until the
test delivers, drops, duplicates or reorders it; time moves only when the test says."""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from mrtm.collab import Beat, Guide, GuideConfig, GuideView, owner_of
from mrtm.semantic.concepts import Content, Participant

#: What the property tests ran, by kind (printed by conftest at the session end).
INTERLEAVINGS: Counter = Counter()

TOPICS = ("architecture", "people", "research")
CONTENTS = {c.id: c for c in (
    Content(f"{t[:2]}{i}", t, "introduction" if i % 2 else "details", f"o{i}")
    for t in TOPICS for i in range(1, 4))}


@dataclass
class World:
    """The shared truth about participants and guide topics (the knowledge bases)."""
    participants: dict[str, Participant]
    topics: dict[str, frozenset[str]]
    delta_bytes: int = 0


class Ctx:
    """A ContextProvider over the World, counting the delta bytes it receives."""

    def __init__(self, world: World, robot: str):
        self.world, self.robot, self.contents = world, robot, CONTENTS

    def export(self, peer, participants):
        return f"{self.robot}>{peer}:{','.join(participants)}".encode()

    def import_(self, peer, data):
        self.world.delta_bytes += len(data)

    def view(self, robot, members):
        return GuideView(robot, self.world.topics[robot],
                         tuple(self.world.participants[p] for p in members))


@dataclass
class Net:
    world: World
    config: GuideConfig
    now: float = 0.0
    guides: dict[str, Guide] = field(default_factory=dict)
    dead: dict[tuple[str, int], Guide] = field(default_factory=dict)
    died: dict[tuple[str, int], float] = field(default_factory=dict)
    heard: dict[tuple[str, int], float] = field(default_factory=dict)
    inflight: list = field(default_factory=list)     # (message, sent at)
    steps: int = 0
    faults: int = 0

    def add(self, robot: str, inc: int = 1) -> Guide:
        g = Guide(robot, lambda m: self.inflight.append((m, self.now)), lambda: self.now,
                  Ctx(self.world, robot), self.config, inc)
        self.guides[robot] = g
        return g

    def deliver(self, i: int) -> None:
        msg, _ = self.inflight.pop(i)
        self.heard[(msg.sender, msg.sender_inc)] = self.now
        g = self.guides.get(msg.to)
        if g is not None:
            g.handle(msg)

    def drop(self, i: int) -> None:
        if isinstance(self.inflight[i][0], Beat):
            return      # the failure-detector assumption: beats get through in time
        self.inflight.pop(i)
        self.faults += 1

    def dup(self, i: int) -> None:
        self.inflight.append(self.inflight[i])

    def advance(self, dt: float) -> None:
        # beats older than one beat interval are delivered before time moves on
        for k in range(len(self.inflight) - 1, -1, -1):
            msg, at = self.inflight[k]
            if isinstance(msg, Beat) and self.now - at >= self.config.beat:
                self.deliver(k)
        self.now += dt
        for g in list(self.guides.values()):
            g.tick()

    def crash(self, robot: str) -> None:
        g = self.guides.pop(robot)
        self.dead[(robot, g.inc)] = g
        self.died[(robot, g.inc)] = self.now
        self.faults += 1

    def restart(self, robot: str, inc: int) -> Guide:
        g = self.add(robot, inc)
        for other in self.guides:
            if other != robot:
                g.meet(other)
        return g

    def rosters(self):
        return [g.roster for g in self.guides.values()] + [g.roster for g in self.dead.values()]

    def check(self, max_dt: float) -> None:
        """The invariant of mrtm.collab.protocol, after every step."""
        self.steps += 1
        rosters = self.rosters()
        for pid in self.world.participants:
            owner = owner_of(pid, rosters)         # raises if records disagree
            if owner is None:                      # dismissed: left the tour
                assert not any(pid in g.roster for g in self.guides.values())
                continue
            robot, inc = owner
            live = self.guides.get(robot)
            if live is None or live.inc != inc:
                key = (robot, inc)
                last = max(self.died[key], self.heard.get(key, 0.0))
                assert self.now <= last + self.config.lease + max_dt, \
                    f"{pid} still with dead {key} at {self.now}"
            held = [g.robot for g in self.guides.values() if pid in g.roster]
            assert len(held) <= 1, f"{pid} in the groups of {held}"

    def settle(self, rounds: int = 40) -> None:
        """Deliver everything, without faults, until no guide has anything in flight."""
        for _ in range(rounds):
            while self.inflight:
                self.deliver(0)
            if not any(g.busy() for g in self.guides.values()) and self._rehomed():
                return
            self.advance(self.config.retry)
        raise AssertionError("the guides did not settle")

    def _rehomed(self) -> bool:
        rosters = self.rosters()
        return all(self.guides.get(owner_of(p, rosters)[0]) is not None
                   and self.guides[owner_of(p, rosters)[0]].inc == owner_of(p, rosters)[1]
                   for p in self.world.participants)
