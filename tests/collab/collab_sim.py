"""A simulated network of guides for the protocol tests: every message is held until the
test delivers, drops, duplicates or reorders it; time moves only when the test says.

The network keeps the protocol's one assumption unless a test breaks it on purpose: a live
guide incarnation is heard by every live peer within a lease. Beats may be lost or delayed
(``beat_loss``) as long as that holds: a beat is dropped only while its pair was heard in
the last half lease, and before time moves on, the newest beat of a pair not heard for
half a lease is delivered. A partition (``partition``) breaks it: nothing crosses for
longer than a lease, each side takes the other for dead (false suspicion), and the run is
checked against the weaker invariant until it has healed and settled.

The invariant checker (:meth:`Net.check`) assumes nothing about the number of guides."""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from mrtm.collab import Beat, Commit, Context, Guide, GuideConfig, GuideView, owner_of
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
    imports: list = field(default_factory=list)      # (importer, from peer)


class Ctx:
    """A ContextProvider over the World, counting the delta bytes it receives."""

    def __init__(self, world: World, robot: str, contents=CONTENTS):
        self.world, self.robot, self.contents = world, robot, contents

    def export(self, peer, participants):
        return f"{self.robot}>{peer}:{','.join(participants)}".encode()

    def import_(self, peer, data):
        self.world.delta_bytes += len(data)
        self.world.imports.append((self.robot, peer))

    def view(self, robot, members):
        return GuideView(robot, self.world.topics[robot],
                         tuple(self.world.participants[p] for p in members))


@dataclass
class Net:
    world: World
    config: GuideConfig
    beat_loss: bool = False
    now: float = 0.0
    guides: dict[str, Guide] = field(default_factory=dict)
    dead: dict[tuple[str, int], Guide] = field(default_factory=dict)
    died: dict[tuple[str, int], float] = field(default_factory=dict)
    heard: dict[tuple[str, int], float] = field(default_factory=dict)
    #: (receiver robot, receiver inc, sender robot, sender inc) -> last delivery
    heard_by: dict[tuple[str, int, str, int], float] = field(default_factory=dict)
    #: the same pairs -> the holdings the receiver last heard from the sender
    told: dict[tuple[str, int, str, int], dict] = field(default_factory=dict)
    inflight: list = field(default_factory=list)     # (message, sent at)
    cut_until: float | None = None                   # a partition lasts until then
    weak: bool = False                               # the failure detector was fooled
    steps: int = 0
    faults: int = 0
    seen: Counter = field(default_factory=Counter)   # the dangerous events this run met

    def add(self, robot: str, inc: int = 1) -> Guide:
        g = Guide(robot, lambda m: self.inflight.append((m, self.now)), lambda: self.now,
                  Ctx(self.world, robot), self.config, inc)
        self.guides[robot] = g
        return g

    # -- the network ----------------------------------------------------------------
    def partitioned(self) -> bool:
        return self.cut_until is not None and self.now < self.cut_until

    def deliver(self, i: int) -> None:
        msg, _ = self.inflight.pop(i)
        if self.partitioned():
            self.faults += 1
            return                      # nothing crosses a partition (two guides: one cut)
        g = self.guides.get(msg.to)
        self.heard[(msg.sender, msg.sender_inc)] = self.now
        if g is None:
            return
        if isinstance(msg, Commit) and (msg.sender, msg.sender_inc) not in self._live():
            self.seen["commit from a dead incarnation"] += 1
        if msg.to_inc not in (0, g.inc):
            self.seen["delivery to an old incarnation"] += 1
        else:       # what the receiver takes in from the sender (it drops the rest)
            pair = (g.robot, g.inc, msg.sender, msg.sender_inc)
            self.heard_by[pair] = self.now
            if isinstance(msg, (Beat, Context)):
                self.told[pair] = dict(msg.holdings)
        g.handle(msg)

    def learn_all(self) -> None:
        """Every guide seeds what the others hold (``Guide.learn``), as at start-up."""
        for g in self.guides.values():
            for o in self.guides.values():
                if o is not g:
                    g.learn(o.robot, o.inc, o.roster.holdings())
                    self.heard_by[(g.robot, g.inc, o.robot, o.inc)] = self.now
                    self.told[(g.robot, g.inc, o.robot, o.inc)] = dict(o.roster.holdings())

    def _live(self) -> set[tuple[str, int]]:
        return {(g.robot, g.inc) for g in self.guides.values()}

    def _gap(self, msg) -> float:
        """How long the receiver of ``msg`` has not heard its sender (0: never yet)."""
        g = self.guides.get(msg.to)
        if g is None or (msg.sender, msg.sender_inc) not in self._live():
            return 0.0
        last = self.heard_by.get((g.robot, g.inc, msg.sender, msg.sender_inc))
        return 0.0 if last is None else self.now - last

    def drop(self, i: int) -> bool:
        """Lose message ``i``; a beat only where the failure detector stays right."""
        msg = self.inflight[i][0]
        if isinstance(msg, Beat) and not self.partitioned():
            if not self.beat_loss or self._gap(msg) > self.config.lease / 2:
                return False
            self.seen["beats lost"] += 1
        self.inflight.pop(i)
        self.faults += 1
        return True

    def dup(self, i: int) -> None:
        self.inflight.append(self.inflight[i])

    def advance(self, dt: float) -> None:
        if not self.partitioned():
            self._keep_heard(dt)
        self.now += dt
        for g in list(self.guides.values()):
            g.tick()

    def _keep_heard(self, dt: float) -> None:
        """Deliver the beats that the failure-detector assumption needs before ``dt``
        passes: every beat older than a beat interval without beat loss, otherwise the
        newest beat of each pair that would go unheard for more than half a lease."""
        if not self.beat_loss:
            due = [k for k, (m, at) in enumerate(self.inflight)
                   if isinstance(m, Beat) and self.now - at >= self.config.beat]
        else:
            newest: dict[tuple, int] = {}
            for k, (m, _) in enumerate(self.inflight):
                if isinstance(m, Beat):
                    newest[(m.to, m.sender, m.sender_inc)] = k
            due = [k for k in newest.values()
                   if self._gap(self.inflight[k][0]) + dt > self.config.lease / 2]
        for k in sorted(due, reverse=True):
            self.deliver(k)

    def partition(self, seconds: float) -> None:
        """Cut the guides apart for ``seconds``; longer than a lease fools the failure
        detector, and the run is held to the weaker invariant from then on."""
        self.cut_until = self.now + seconds
        self.weak = self.weak or seconds > self.config.lease
        self.seen["partitions"] += 1
        self.faults += 1

    def known(self, robot: str) -> bool:
        """Every other live guide knows what ``robot`` holds, from its beats or from
        having committed it to ``robot``: were it to die now, they would re-home its
        group. (A guide that dies before its next beat takes what it admitted or
        re-homed since with it: the protocol's documented limit, not tested here.)"""
        g = self.guides[robot]
        for o in self.guides.values():
            if o is g:
                continue
            told = self.told.get((o.robot, o.inc, robot, g.inc), {})
            for pid, epoch in g.roster.holdings():
                rec = o.roster.record(pid)
                given = rec is not None and (rec.holder, rec.holder_inc) == (robot, g.inc) \
                    and rec.epoch >= epoch
                if not given and told.get(pid, 0) < epoch:
                    return False
        return True

    def crash(self, robot: str) -> None:
        g = self.guides.pop(robot)
        if any(isinstance(m, Commit) and robot in (m.sender, m.to) for m, _ in self.inflight):
            self.seen["crash with a Commit in flight"] += 1
        if g.busy():
            self.seen["crash mid-exchange"] += 1
        self.dead[(robot, g.inc)] = g
        self.died[(robot, g.inc)] = self.now
        self.faults += 1

    def restart(self, robot: str) -> Guide:
        inc = 1 + max(i for r, i in self.dead if r == robot)
        g = self.add(robot, inc)
        for other in self.guides:
            if other != robot:
                g.meet(other)
        return g

    def rosters(self):
        return [g.roster for g in self.guides.values()] + [g.roster for g in self.dead.values()]

    # -- the invariant --------------------------------------------------------------
    def check(self, max_dt: float, strict: bool | None = None) -> None:
        """The invariant of mrtm.collab.protocol, for any number of guides: (1) the
        records at the highest epoch name one guide incarnation (``owner_of`` raises
        otherwise), alive or dead for less than a lease (plus one time step); (2) at most
        one live guide holds the participant. After a partition fooled the failure
        detector (``weak``) only (1) is asked, until the run has healed and settled."""
        self.steps += 1
        strict = not self.weak if strict is None else strict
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
            if strict:
                assert len(held) <= 1, f"{pid} in the groups of {held} at {self.now}"

    def check_settled(self) -> None:
        """(3): nothing in flight, so every participant is in exactly one live group,
        its owner's."""
        rosters = self.rosters()
        for pid in self.world.participants:
            owner = owner_of(pid, rosters)
            if owner is None:
                continue
            held = [(g.robot, g.inc) for g in self.guides.values() if pid in g.roster]
            assert held == [owner], f"{pid} held by {held}, owned by {owner} after settling"

    def settle(self, max_dt: float, rounds: int = 60) -> None:
        """Deliver everything, without faults, until no guide has anything in flight,
        checking the invariant after every delivery and every step of time; then the
        strict invariant and (3)."""
        while self.partitioned():          # time runs on until the partition heals
            self.advance(min(self.config.retry, self.cut_until - self.now))
            self.check(max_dt)
        for _ in range(rounds):
            while self.inflight:
                self.deliver(0)
                self.check(max_dt)
                self.seen["deliveries while settling"] += 1
            if not any(g.busy() for g in self.guides.values()) and self.rehomed() \
                    and (not self.weak or self._one_holder_each()):
                self.check(max_dt, strict=True)
                self.check_settled()
                return
            self.advance(self.config.retry)
            self.check(max_dt)
        raise AssertionError("the guides did not settle")

    def rehomed(self) -> bool:
        """Every participant belongs to a live guide (none waits to be re-homed)."""
        rosters = self.rosters()
        for p in self.world.participants:
            owner = owner_of(p, rosters)
            if owner is not None and (owner[0] not in self.guides
                                      or self.guides[owner[0]].inc != owner[1]):
                return False
        return True

    def _one_holder_each(self) -> bool:
        return all(sum(p in g.roster for g in self.guides.values()) <= 1
                   for p in self.world.participants)
