"""A simulated network of guides for the protocol tests: every message is held until the
test delivers, drops, duplicates or reorders it; time moves only when the test says.

The network keeps the protocol's assumptions unless a test breaks them on purpose: a live
guide incarnation is heard by every live peer within a lease, and (``max_age``) a message
older than a lease is never delivered (the signed team bus drops it). Beats may
be lost or delayed (``beat_loss``) as long as the first holds: a beat is dropped only while
its pair was heard in the last half lease, and before time moves on, the newest beat of a
pair not heard for half a lease is delivered. A partition (``partition``) breaks it:
nothing crosses between its sides for longer than a lease, each side takes the other for
dead (false suspicion), and the run is checked against the weaker invariant until it has
healed and settled.

The invariant checker (:meth:`Net.check`) assumes nothing about the number of guides."""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from types import SimpleNamespace

from mrtm.collab import Beat, Commit, Context, Guide, GuideConfig, GuideView, owner_of
from mrtm.collab.roster import HELD as HELD_STATE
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
class _Counted:
    """A roster seen through ``keep(record)``: the records that still count."""
    roster: object
    keep: object

    def record(self, pid: str):
        rec = self.roster.record(pid)
        return rec if rec is not None and self.keep(rec) else None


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
    sides: tuple = ()                                # ... between these sets of robots
    #: admitted, not yet confirmed by the admitting incarnation: pid -> (robot, inc)
    unconfirmed: dict = field(default_factory=dict)
    admissions: int = 0
    longest_wait: float = 0.0                        # the longest a group waited re-homing
    #: messages older than this are dropped, not delivered (the signed team bus drops what
    #: is older than its window); None: any delay
    max_age: float | None = None
    born: dict = field(default_factory=dict)         # (robot, inc) -> when it started
    incs: dict = field(default_factory=dict)         # robot -> (its incarnation, roster)
    weak: bool = False                               # the failure detector was fooled
    steps: int = 0
    faults: int = 0
    seen: Counter = field(default_factory=Counter)   # the dangerous events this run met

    def add(self, robot: str, inc: int = 1) -> Guide:
        self.born[(robot, inc)] = self.now
        g = Guide(robot, lambda m: self.inflight.append((m, self.now)), lambda: self.now,
                  Ctx(self.world, robot), self.config, inc)
        self.guides[robot] = g
        self.incs[robot] = (inc, g.roster)
        return g

    # -- the network ----------------------------------------------------------------
    def partitioned(self) -> bool:
        return self.cut_until is not None and self.now < self.cut_until

    def crosses(self, msg) -> bool:
        """Does ``msg`` go between two sides of a partition under way?"""
        if not self.partitioned():
            return False
        if not self.sides:
            return True                 # every guide on its own
        side = next((k for k, s in enumerate(self.sides) if msg.sender in s), -1)
        return msg.to not in (self.sides[side] if side >= 0 else ())

    def deliver(self, i: int) -> None:
        msg, sent = self.inflight.pop(i)
        if self.crosses(msg):
            self.faults += 1
            return                      # nothing crosses a partition
        if self.max_age is not None and self.now - sent > self.max_age:
            self.seen["messages older than a lease dropped"] += 1
            return                      # the signed bus drops what is older than its window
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
        """How long the receiver of ``msg`` has not heard its sender (never: since the
        later of the two incarnations started)."""
        g = self.guides.get(msg.to)
        if g is None or (msg.sender, msg.sender_inc) not in self._live():
            return 0.0
        last = self.heard_by.get((g.robot, g.inc, msg.sender, msg.sender_inc))
        if last is None:
            last = max(self.born.get((g.robot, g.inc), 0.0),
                       self.born.get((msg.sender, msg.sender_inc), 0.0))
        return self.now - last

    def drop(self, i: int) -> bool:
        """Lose message ``i``; a beat only where the failure detector stays right."""
        msg = self.inflight[i][0]
        if isinstance(msg, Beat) and not self.crosses(msg):
            if not self.beat_loss or self._gap(msg) > self.config.lease / 2:
                return False
            self.seen["beats lost"] += 1
        self.inflight.pop(i)
        self.faults += 1
        return True

    def dup(self, i: int) -> None:
        self.inflight.append(self.inflight[i])

    def advance(self, dt: float) -> None:
        if not self.partitioned() or self.sides:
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
                   if isinstance(m, Beat) and self.now - at >= self.config.beat
                   and not self.crosses(m)]
        else:
            newest: dict[tuple, int] = {}
            for k, (m, _) in enumerate(self.inflight):
                if isinstance(m, Beat) and not self.crosses(m):
                    newest[(m.to, m.sender, m.sender_inc)] = k
            due = [k for k in newest.values()
                   if self._gap(self.inflight[k][0]) + dt > self.config.lease / 2]
        for k in sorted(due, reverse=True):
            self.deliver(k)

    def partition(self, seconds: float, sides=()) -> None:
        """Cut the guides apart for ``seconds`` (each on its own, or into ``sides``: sets
        of robots); longer than a lease fools the failure detector, and the run is held to
        the weaker invariant from then on."""
        self.cut_until = self.now + seconds
        self.sides = tuple(frozenset(s) for s in sides)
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

    def admit(self, robot: str, participant: Participant) -> None:
        """A visitor joins ``robot``'s group; checked as a participant once confirmed."""
        self.world.participants[participant.id] = participant
        g = self.guides[robot]
        g.admit(participant.id)
        self.unconfirmed[participant.id] = (robot, g.inc)
        self.admissions += 1

    def _track(self) -> None:
        """A guide held dead by a peer goes on as a new incarnation: its old one is dead
        from now on, with the roster it had."""
        for robot, g in self.guides.items():
            inc, roster = self.incs[robot]
            if g.inc != inc:
                self.dead[(robot, inc)] = SimpleNamespace(roster=roster, log=[])
                self.died[(robot, inc)] = self.born[(robot, g.inc)] = self.now
                self.incs[robot] = (g.inc, g.roster)
                self.seen["a guide held dead went on as a new incarnation"] += 1

    def _promote(self) -> None:
        """Admissions their guide (still up) confirmed count from now on."""
        for pid, (robot, inc) in list(self.unconfirmed.items()):
            g = self.guides.get(robot)
            if g is not None and g.inc == inc and g.confirmed(pid):
                del self.unconfirmed[pid]
                self.seen["admissions confirmed"] += 1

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

    def rosters(self, counting: bool = False):
        """Every roster, or (``counting``) views of them with the records that still
        count: every record of a live guide; a dead incarnation's while something it sent
        may still change a live guide. Once every live guide has fenced it, or with
        ``max_age`` once its last message is too old to be delivered, none counts; and a
        guide that never heard of it (restarted since) takes in at most its group from a
        late beat, so its tombstones (given, left) count only while a guide that knew it
        has not fenced it."""
        views = [g.roster for g in self.guides.values()]
        if not counting:
            return views + [g.roster for g in self.dead.values()]
        for key, g in self.dead.items():
            if self.max_age is not None and self.now > self.died[key] + self.max_age:
                continue
            robot, inc = key
            unfenced = [x for x in self.guides.values() if not x.peers.is_dead(robot, inc)]
            knew = any((p := x.peers.get(robot)) is not None and p.inc == inc
                       for x in unfenced)
            if unfenced:
                views.append(_Counted(g.roster, lambda rec, knew=knew:
                                      knew or rec.state == HELD_STATE))
        return views

    def owner(self, pid: str, strict: bool):
        """``(robot, inc)`` that ``pid`` belongs to: the top key over the records that
        still count and what the live guides know (their ledgers: a departure, or a
        hand-over whose records died with a guide); None: it left the tour; (): nothing
        counts, it waits to be re-homed. Strict: the records that count must agree at
        their top epoch (owner_of raises), unless a partition fooled the failure detector
        (both sides may have made one epoch); ties between keys are ordered by holder, as
        the guides order them."""
        rosters = self.rosters(counting=True)
        recs = [r.record(pid) for r in rosters if r.record(pid) is not None]
        if strict and recs and not self.weak:      # a partition leaves ties behind
            owner_of(pid, rosters)
        keys = [(r.epoch, r.holder, r.holder_inc) for r in recs] + [
            g.ledger.get(pid) for g in self.guides.values() if pid in g.ledger]
        if not keys:
            return ()
        _, holder, inc = max(keys)
        return (holder, inc) if holder else None

    def rehome_bound(self, max_dt: float) -> float:
        """How long a group may stay with a dead guide after the last death (or the last
        message heard of a dead incarnation): a lease for each live guide to notice, a beat
        and half a lease for its word to arrive, a time step for each."""
        cfg = self.config
        return 1.5 * cfg.lease + cfg.beat + 3 * max_dt

    # -- the invariant --------------------------------------------------------------
    def check(self, max_dt: float, strict: bool | None = None) -> None:
        """The invariant of mrtm.collab.protocol, for any number of guides: (1) the
        records at the highest epoch that still count name one guide incarnation
        (``owner_of`` raises otherwise), alive, or dead for less than ``rehome_bound``
        after the last death; (2) at most one live guide holds the participant. After a
        partition fooled the failure detector (``weak``) only (1) is asked, ties at the
        top epoch ordered by holder, until the run has healed and settled. An admission
        counts once its guide confirmed it; before, only (2) is asked."""
        self.steps += 1
        strict = not self.weak if strict is None else strict
        self._track()
        self._promote()
        deaths = [max(t, self.heard.get(k, 0.0)) for k, t in self.died.items()]
        for pid in self.world.participants:
            held = [g.robot for g in self.guides.values() if pid in g.roster]
            if strict:
                assert len(held) <= 1, f"{pid} in the groups of {held} at {self.now}"
            if pid in self.unconfirmed:
                continue
            owner = self.owner(pid, strict)        # raises if records disagree
            if owner is None:                      # dismissed: left the tour
                assert not held or not strict, f"{pid} left, yet held by {held}"
                continue
            live = self.guides.get(owner[0]) if owner else None
            if live is None or live.inc != owner[1]:
                waited = self.now - max(deaths)
                self.longest_wait = max(self.longest_wait, waited)
                assert waited <= self.rehome_bound(max_dt), \
                    f"{pid} still with dead {owner or 'nobody'} at {self.now}"

    def check_settled(self) -> None:
        """(3): nothing in flight, so every participant is in exactly one live group,
        its owner's."""
        for pid in self.world.participants:
            if pid in self.unconfirmed:
                continue
            owner = self.owner(pid, strict=True)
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
                    and self._ledgers_agree() and (not self.weak or self._one_holder_each()):
                self.check(max_dt, strict=True)
                self.check_settled()
                return
            self.advance(self.config.retry)
            self.check(max_dt)
        raise AssertionError("the guides did not settle")

    def rehomed(self) -> bool:
        """Every participant belongs to a live guide (none waits to be re-homed)."""
        for p in self.world.participants:
            if p in self.unconfirmed:
                continue
            owner = self.owner(p, strict=not self.weak)
            if owner is not None and (not owner or owner[0] not in self.guides
                                      or self.guides[owner[0]].inc != owner[1]):
                return False
        return True

    def _ledgers_agree(self) -> bool:
        """Every live guide knows the same owner of every participant (the beats have
        carried every fact everywhere)."""
        for p in self.world.participants:
            if p in self.unconfirmed:
                continue
            if len({g.ledger.get(p) for g in self.guides.values()}) > 1:
                return False
        return True

    def _one_holder_each(self) -> bool:
        return all(sum(p in g.roster for g in self.guides.values()) <= 1
                   for p in self.world.participants)
