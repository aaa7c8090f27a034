"""One guided tour of a test set in simulated time, with the project's own algorithms.

Discrete events, one pending event per robot, taken in time order (ties: robot id). A
robot goes to the next stop of its plan at ``speed_mps`` over the building's shortest
paths; on arrival it tells the stop's content (``intro_s`` / ``details_s`` each) to its
group as it is then, recording one GuidedTour per item in its own KnowledgeBase; when it
has finished telling it decides: exchange participants (if its strategy says so and a
peer is on its floor), then its next stop. Plans come from ``mrtm.planner``
(``select_topic``: Fig. 7, Eq. 1; ``plan_delivery``), transfers from
``mrtm.collab.matching.choose_transfers``, context from ``KnowledgeBase.export_delta`` /
``import_delta`` (the receiver's version vector travels with the request, so a tour
record reaches each robot once). A plan is redone when the group changed since it was made.

Knowledge: the planner and the matching read ``hasKnowledge`` back from the deciding
robot's KnowledgeBase (inferred by the ontology's SWRL rule 2 from the recorded tours and
the tours received in deltas). Group membership is kept here, not as ``hasParticipant``:
rule 1 has no time in it, so asserting it would make a participant who joins a robot
"know" every tour that robot gave before. A ledger of what each participant really heard
is kept for the metrics; ``knowledge="ledger"`` plans from it and runs no knowledge base
at all (no tours recorded, no deltas: same plans, see tests/evaluation; for the large
beyond-the-paper runs).

Exchanges (paper §5.3.2, taking over): ``interests`` once at the start; ``own_knowledge``
and ``others_knowledge`` each time two robots are on the same floor. "Each time" is one
exchange per encounter: a pair exchanges again only after one of them has changed floor
(``exchange="every_stop"``: at every decision on a shared floor). Transfers use
``keep_one=False`` by default (a robot may give its whole group away; the live guides keep
one). A robot with nothing left to tell goes to the floor of the nearest robot still
touring (exchange strategies only; ``wander=False``: it stays); the tour ends when every
robot is idle and every pair of idle robots has met without a transfer. The overlap rule
of §5.4 (``path_rule``) keeps a robot off the next stop of a lower-id robot. Each of
these choices is measured against the other by ``mrtm.evaluation.differences``.
"""
from __future__ import annotations

import heapq
import logging
from dataclasses import dataclass, field
from datetime import datetime, timedelta

from mrtm.collab.matching import STRATEGIES, strategy
from mrtm.core.languages import group_language
from mrtm.robot.distances import BuildingDistances
from mrtm.evaluation.generator import TestSet
from mrtm.kb import KnowledgeBase
from mrtm.planner import (DETAIL_THRESHOLD, Coverage, Stop, plan_delivery, replan_next,
                          select_topic)
from mrtm.semantic.concepts import DETAILS, GuidedTour, Participant, Robot

log = logging.getLogger(__name__)

__all__ = ["BASELINES", "experiment_names", "SimConfig", "TourResult", "simulate"]

#: The experiments without exchange: topics in alphabetical order, or by ContentGain.
BASELINES = ("random", "ordered")


def experiment_names() -> tuple[str, ...]:
    """The baselines, then every registered matching strategy (mrtm.collab.STRATEGIES)."""
    return BASELINES + tuple(STRATEGIES)


def _exchanges_on_floors(name: str) -> bool:
    return name in STRATEGIES and strategy(name).exchange == "floor"


_EPOCH = datetime(2011, 12, 18, 7, 30, 0)


@dataclass(frozen=True)
class SimConfig:
    """How one tour is simulated; ``strategy`` is one of :func:`experiment_names`."""
    strategy: str = "ordered"
    speed_mps: float = 0.75
    intro_s: float = 30.0
    details_s: float = 30.0
    transfer_cost: float = 0.0
    keep_one: bool = False               # True: a taker never empties the owner's group
    wander: bool = True                  # an idle robot goes to the nearest touring one
    path_rule: bool = True               # off a lower id's next stop (paper §5.4)
    exchange: str = "encounter"          # encounter | every_stop
    knowledge: str = "kb"                # kb | ledger
    full_kb: bool = False                # load the whole test set into every robot's KB
    ontology: str | None = None          # the robots' ontology file (None: Guided Tour)
    detail_threshold: float = DETAIL_THRESHOLD
    max_events: int = 200_000
    max_time_s: float | None = None      # a tour window: no stop is started after it
    #: the robots' languages, in turn (None: no languages, everyone hears everything);
    #: a member hears an item only when their group is toured in their language
    languages: tuple[tuple[str, ...], ...] | None = None
    language_aware: bool = True          # the exchange knows languages (the live rule)

    def __post_init__(self):
        if self.strategy not in experiment_names():
            raise ValueError(f"unknown strategy {self.strategy!r}; one of {experiment_names()}")
        if self.exchange not in ("encounter", "every_stop"):
            raise ValueError(f"exchange must be 'encounter' or 'every_stop', not {self.exchange!r}")
        if self.knowledge not in ("kb", "ledger"):
            raise ValueError(f"knowledge must be 'kb' or 'ledger', not {self.knowledge!r}")
        if self.speed_mps <= 0:
            raise ValueError("speed_mps must be positive")


@dataclass
class TourResult:
    """What one simulated tour gave: per-participant hearing, the tours, the transfers.

    ``relevant`` is the paper's (§6.2): the items on a participant's interests that a
    robot of the set knows; ``relevant_strict`` every item of the building on them. A
    robot tells only what it knows, so what was heard of either is the same: the two
    coverages differ by their denominators only."""
    strategy: str
    heard: dict[str, set[str]]               # participant -> content ids heard
    relevant: dict[str, frozenset[str]]      # participant -> relevant content ids
    provided: list[tuple[float, int]]        # (time, relevant new items) per told item
    transfers: list[tuple[float, str, str, str]]   # (time, participant, from, to)
    groups: dict[str, tuple[str, ...]]       # final groups
    end_time: float
    exchanges: int = 0
    delta_bytes: int = 0
    tours_shipped: int = 0                   # tour records in the deltas (kb mode)
    update_ms: list[float] = field(default_factory=list)    # per recorded tour
    delta_ms: list[float] = field(default_factory=list)     # per imported delta
    kbs: dict[str, KnowledgeBase] = field(default_factory=dict, repr=False)
    relevant_strict: dict[str, frozenset[str]] = field(default_factory=dict)
    rerouted: int = 0                        # stops changed by the overlap rule
    locations: dict[str, str] = field(default_factory=dict)    # where each robot ended

    def coverage(self, participant: str, strict: bool = False) -> float:
        """Share of the participant's relevant content it heard (1.0 if nothing relevant);
        ``strict``: of every item of the building on its interests."""
        rel = (self.relevant_strict if strict else self.relevant)[participant]
        return len(self.heard[participant] & rel) / len(rel) if rel else 1.0

    def pooled(self, strict: bool = False) -> float:
        """Relevant items heard over relevant items, summed over the participants."""
        relevant = self.relevant_strict if strict else self.relevant
        total = sum(len(r) for r in relevant.values())
        got = sum(len(self.heard[p] & r) for p, r in relevant.items())
        return got / total if total else 1.0

    @property
    def pooled_coverage(self) -> float:
        """The paper's coverage (docs/results.md ``coverage``) of this tour."""
        return self.pooled()


class _Guide:
    def __init__(self, robot: Robot, kb: KnowledgeBase | None, start: str,
                 languages: tuple[str, ...] = ()):
        self.id = robot.id
        self.languages = languages
        self.topics = frozenset(robot.topics)
        self.kb = kb
        self.group: list[str] = list(robot.participants)
        self.location = start
        self.origin = start
        self.depart = self.arrive = 0.0
        self.topic: str | None = None
        self.plan: list[Stop] = []
        self.planned_for: tuple[str, ...] | None = None
        self.stop: Stop | None = None
        self.idle = False
        self.visits = 0          # floor changes so far (for encounters)
        self.tours = 0
        self.told: set[str] = set()      # content ids told (the ledger of its tours)
        self.pending = 0         # seq of the one event that counts
        self.next_time = 0.0


class _Tour:
    def __init__(self, test: TestSet, cfg: SimConfig, matching=None):
        self.test, self.cfg = test, cfg
        self.matching = matching
        self.dist = _distances(test)
        self.contents = test.contents
        self.content_list = sorted(test.contents.values(), key=lambda c: c.id)
        self.people = test.participants
        self.heard = {p: set(self.people[p].knowledge) for p in self.people}
        # what was told to each participant's group: the same as heard, but for a member
        # whose group is toured in another language (who hears nothing of it)
        self.told_to = {p: set(self.people[p].knowledge) for p in self.people}
        self.relevant = {p: test.relevant(p) for p in self.people}
        self.relevant_strict = {p: test.relevant_strict(p) for p in self.people}
        self.guides: dict[str, _Guide] = {}
        for i, r in enumerate(test.robots):
            kb = None
            if cfg.knowledge == "kb":
                # one short-lived process per tour: a fixed origin keeps the deltas
                # reproducible, and the collector is left alone (mrtm.kb.heap)
                kb = KnowledgeBase(cfg.ontology, robot=r.id, origin=r.id, freeze_every=None)
                if cfg.full_kb:
                    kb.add_graph(test.to_graph())
                for pid in r.participants:
                    kb.add(kb.profile_triples(self.people[pid]))
            self.guides[r.id] = _Guide(r, kb, test.start, () if cfg.languages is None else
                                       cfg.languages[i % len(cfg.languages)])
        self.events: list[tuple[float, str, int, str]] = []
        self.seq = 0
        self.provided_log: list[tuple[float, int]] = []
        self.transfers: list[tuple[float, str, str, str]] = []
        self.met: dict[tuple[str, str], tuple[int, int]] = {}
        self.settled: set[tuple[str, str]] = set()
        self.exchanges = self.delta_bytes = self.tours_shipped = self.rerouted = 0
        self.update_ms: list[float] = []
        self.delta_ms: list[float] = []
        self.now = 0.0

    # -- state ------------------------------------------------------------------
    def floor_at(self, g: _Guide, t: float) -> int | None:
        """The robot's floor at t; None while riding the elevator between floors."""
        here, there = self.dist.floor(g.origin), self.dist.floor(g.location)
        if t >= g.arrive or here == there:
            return there
        return None

    def knowledge(self, g: _Guide, pid: str) -> frozenset[str]:
        if self.cfg.knowledge == "ledger":
            return frozenset(self.told_to[pid])
        return g.kb.knowledge(pid)

    def participants(self, g: _Guide, ids) -> tuple[Participant, ...]:
        aware = self.cfg.languages is not None and self.cfg.language_aware
        return tuple(Participant(pid, self.people[pid].interests, self.knowledge(g, pid),
                                 {"language": self.people[pid].language} if aware else {})
                     for pid in ids)

    def hearers(self, g: _Guide) -> list[str]:
        """Who of g's group hears what it tells: with languages, the members whose
        language the group is toured in (the others are told it, in another)."""
        if self.cfg.languages is None:
            return list(g.group)
        spoken = group_language([self.people[p].language for p in g.group], g.languages)
        return [p for p in g.group if self.people[p].language == spoken]

    def check_groups(self) -> None:
        seen = [p for g in self.guides.values() for p in g.group]
        if sorted(seen) != sorted(self.people):
            raise AssertionError(f"groups broken at t={self.now}: {seen}")

    def schedule(self, t: float, g: _Guide, kind: str) -> None:
        """Make (t, kind) g's one pending event; an earlier pending one is dropped."""
        self.seq += 1
        g.pending, g.next_time = self.seq, t
        heapq.heappush(self.events, (t, g.id, self.seq, kind))

    # -- planning -----------------------------------------------------------------
    def others(self, g: _Guide) -> list[Coverage]:
        return [Coverage(o.id, o.topic, o.location) for o in self.guides.values()
                if o.id != g.id]

    def replan(self, g: _Guide) -> None:
        """A plan for g's group: the current topic's rest, else the next topic (Fig. 7)."""
        group = self.participants(g, g.group)
        g.planned_for = tuple(g.group)
        others = self.others(g)
        kw = {"detail_threshold": self.cfg.detail_threshold}
        topics = set(g.topics)
        topic = g.topic
        while True:
            if topic is not None:
                robot = Robot(g.id, topics=frozenset(topics), location=g.location,
                              participants=tuple(g.group), current_topic=topic)
                plan = plan_delivery(robot, topic, group, self.content_list, self.dist,
                                     others, **kw)
                if plan:
                    g.topic, g.plan = topic, list(plan)
                    return
                topics.discard(topic)
            robot = Robot(g.id, topics=frozenset(topics), location=g.location,
                          participants=tuple(g.group))
            sel = select_topic(robot, group, self.content_list, self.dist, others, **kw)
            if sel.selected is None:
                g.topic, g.plan = None, []
                return
            topic = (min(row.topic for row in sel.ranking) if self.cfg.strategy == "random"
                     else sel.selected)

    # -- telling --------------------------------------------------------------------
    def tell(self, g: _Guide, stop: Stop, t: float) -> float:
        """Record the stop's tours in g's KB; return how long the telling takes."""
        stamp = (_EPOCH + timedelta(seconds=int(t))).isoformat()
        duration = 0.0
        hearers = self.hearers(g)
        for cid in stop.contents:
            g.tours += 1
            g.told.add(cid)
            if g.kb is not None:
                g.kb.record_tour(GuidedTour(f"{g.id}_t{g.tours}", cid, g.id, tuple(g.group),
                                            stamp))
                self.update_ms.append(g.kb.last_update_ms)
            gain = 0
            for pid in g.group:          # what the guides believe told (they plan on it)
                self.told_to[pid].add(cid)
            for pid in hearers:
                if cid not in self.heard[pid]:
                    self.heard[pid].add(cid)
                    gain += cid in self.relevant[pid]
            self.provided_log.append((t, gain))
            duration += self.cfg.details_s if self.contents[cid].level == DETAILS \
                else self.cfg.intro_s
        return duration

    # -- exchange -------------------------------------------------------------------
    def view(self, at: _Guide, of: _Guide):
        """``of`` as ``at`` knows it after the exchange of context."""
        covered = frozenset(of.told) if at.kb is None else at.kb.covered(of.id)
        aware = self.cfg.languages is not None and self.cfg.language_aware
        return self.matching.GuideView(of.id, of.topics, self.participants(at, of.group),
                                       covered, of.languages if aware else ())

    def exchange(self, a: _Guide, b: _Guide, t: float) -> int:
        """Deltas both ways, then each robot takes over the other's better-fitting
        participants (lower id first). Returns the number of participants moved."""
        self.exchanges += 1
        for src, dst in ((a, b), (b, a)) if self.cfg.knowledge == "kb" else ():
            # the receiver asks with its version vector, so only what it lacks travels
            data = src.kb.export_delta(dst.id, src.group, peer_has=dst.kb.version_vector())
            self.delta_bytes += len(data)
            self.tours_shipped += data.count(b"\nT ")
            dst.kb.import_delta(data)
            self.delta_ms.append(dst.kb.last_update_ms)
        moved = 0
        for taker, owner in sorted(((a, b), (b, a)), key=lambda pair: pair[0].id):
            ids = self.matching.choose_transfers(
                self.cfg.strategy, self.view(taker, owner), self.view(taker, taker),
                self.contents, transfer_cost=self.cfg.transfer_cost, keep_one=self.cfg.keep_one,
                detail_threshold=self.cfg.detail_threshold)
            for pid in ids:
                owner.group.remove(pid)
                taker.group.append(pid)
                self.transfers.append((t, pid, owner.id, taker.id))
                log.debug("t=%.0f %s takes over %s from %s", t, taker.id, pid, owner.id)
            moved += len(ids)
        if moved:
            self.check_groups()
        return moved

    def meet(self, g: _Guide, t: float) -> None:
        """Exchange with every robot on g's floor that g has not met there yet (two idle
        robots that have not settled always exchange)."""
        if not _exchanges_on_floors(self.cfg.strategy):
            return
        floor = self.dist.floor(g.location)
        for o in sorted(self.guides.values(), key=lambda x: x.id):
            if o is g or self.floor_at(o, t) != floor:
                continue
            pair = tuple(sorted((g.id, o.id)))
            stamp = (g.visits, o.visits) if g.id < o.id else (o.visits, g.visits)
            both_idle = g.idle and o.idle and pair not in self.settled
            if self.cfg.exchange == "encounter" and self.met.get(pair) == stamp \
                    and not both_idle:
                continue
            self.met[pair] = stamp
            moved = self.exchange(g, o, t)
            if moved:
                self.settled.clear()
                if o.idle:
                    o.idle = False
                    self.schedule(max(t, o.arrive), o, "decide")
            elif g.idle and o.idle:
                self.settled.add(pair)

    # -- events ---------------------------------------------------------------------
    def go(self, g: _Guide, place: str, t: float, kind: str, stop: Stop | None = None):
        g.origin, g.depart = g.location, t
        if self.dist.floor(place) != self.dist.floor(g.location):
            g.visits += 1
        g.arrive = t + self.dist.distance(g.location, place) / self.cfg.speed_mps
        g.location, g.stop = place, stop
        self.schedule(g.arrive, g, kind)

    def decide(self, g: _Guide, t: float) -> None:
        self.meet(g, t)
        if g.planned_for != tuple(g.group) or not g.plan:
            self.replan(g)
        if g.plan:
            g.idle = False
            stop = self.next_stop(g)
            self.go(g, stop.location, t, "arrive", stop)
            return
        g.idle = True
        self.wander(g, t)

    def next_stop(self, g: _Guide) -> Stop:
        """The next stop of g's plan, taken out of it. Under the overlap rule (paper §5.4,
        as the live guides apply it: ``mrtm.planner.replan_next``) a guide whose next stop
        is where a lower-id guide is going or telling takes its nearest stop that is not;
        when every one is, it goes anyway (a live guide waits once, then goes)."""
        if self.cfg.path_rule:
            announced = {o.id: o.stop.location for o in self.guides.values()
                         if o is not g and not o.idle and o.stop is not None}
            nxt = replan_next(g.id, g.location, [s.location for s in g.plan], announced,
                              self.dist)
            if nxt is not None and nxt != g.plan[0].location:
                self.rerouted += 1
                return g.plan.pop(next(i for i, s in enumerate(g.plan) if s.location == nxt))
        return g.plan.pop(0)

    def wander(self, g: _Guide, t: float) -> None:
        """An idle robot of a floor strategy goes where it may still meet someone: the
        nearest robot still touring, else the nearest lower-id idle robot it has not
        settled with (the lowest id waits), so idle robots never chase each other."""
        if not (self.cfg.wander and _exchanges_on_floors(self.cfg.strategy)):
            return
        active = [o for o in self.guides.values() if not o.idle]
        pool = active or [o for o in self.guides.values() if o.id < g.id
                          and tuple(sorted((g.id, o.id))) not in self.settled]
        if not pool:
            return
        target = min(pool, key=lambda o: (self.dist.distance(g.location, o.location), o.id))
        lift = self.test.building.elevator(self.dist.floor(target.location))
        if self.dist.floor(lift) != self.dist.floor(g.location):
            self.go(g, lift, t, "decide")
        elif active:
            self.schedule(max(t, target.next_time) + 1e-3, g, "decide")
        elif target.next_time > t:
            self.schedule(target.next_time + 1e-3, g, "decide")

    def run(self) -> TourResult:
        if self.cfg.strategy in STRATEGIES and strategy(self.cfg.strategy).exchange == "start":
            ids = sorted(self.guides)
            for i, a in enumerate(ids):
                for b in ids[i + 1:]:
                    self.exchange(self.guides[a], self.guides[b], 0.0)
        for g in sorted(self.guides.values(), key=lambda x: x.id):
            self.schedule(0.0, g, "decide")
        n = 0
        while self.events:
            t, rid, seq, kind = heapq.heappop(self.events)
            g = self.guides[rid]
            if seq != g.pending:
                continue
            if self.cfg.max_time_s is not None and t > self.cfg.max_time_s:
                continue        # the window is over: no stop reached after it is told
            self.now = t
            n += 1
            if n > self.cfg.max_events:
                raise RuntimeError(f"tour of set {self.test.seed} did not end in "
                                   f"{self.cfg.max_events} events")
            if kind == "arrive":
                if g.planned_for != tuple(g.group):
                    self.decide(g, t)
                else:
                    self.schedule(t + self.tell(g, g.stop, t), g, "decide")
            else:
                self.decide(g, t)
        self.check_groups()
        return TourResult(self.cfg.strategy, self.heard, self.relevant, self.provided_log,
                          self.transfers, {g.id: tuple(g.group) for g in self.guides.values()},
                          self.now, self.exchanges, self.delta_bytes, self.tours_shipped,
                          self.update_ms, self.delta_ms,
                          {g.id: g.kb for g in self.guides.values() if g.kb is not None},
                          self.relevant_strict, self.rerouted,
                          {g.id: g.location for g in self.guides.values()})


_DISTANCES: dict[int, BuildingDistances] = {}


def _distances(test: TestSet) -> BuildingDistances:
    b = test.building
    if id(b) not in _DISTANCES:
        _DISTANCES[id(b)] = BuildingDistances(b)
    return _DISTANCES[id(b)]


def simulate(test: TestSet, cfg: SimConfig = SimConfig()) -> TourResult:
    """Simulate one tour of ``test`` under ``cfg``; every robot starts at t = 0."""
    matching = None
    if cfg.strategy not in BASELINES:
        from mrtm.collab import matching
    return _Tour(test, cfg, matching).run()
