"""Property tests of the exchange protocol: one group per participant through loss,
duplication, reordering, delays, lost and late beats, a guide crashing (restarting or not)
with a hand-over in flight, messages reaching an old incarnation, and partitions longer
than the lease; the invariant is checked after every step, settling included.

The generator leans toward danger: most worlds have transfers due, crashes prefer a guide
with a Commit in flight, deliveries prefer Commits and messages to or from an old
incarnation. Examples are derandomized (the same in every run of ``make test``);
``MRTM_COLLAB_PROFILE=large`` runs ten times as many, ``MRTM_COLLAB_SEED=N`` other ones.
"""
from __future__ import annotations

import os

from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from collab_sim import CONTENTS, INTERLEAVINGS, TOPICS, Net, World
from mrtm.collab import (GIVE, STRATEGIES, TAKE, Accept, Beat, Commit, GuideConfig, GuideView,
                         Take, choose_transfers)
from mrtm.semantic.concepts import Participant

CONFIG = GuideConfig(timeout=4.0, retry=1.0, beat=1.0, lease=8.0)
DTS = (0.25, 0.5, 1.0, 2.0, 3.0)
MAX_DT = max(DTS)
TWO = ("c1", "c2")
THREE = ("c1", "c2", "c3")

_SCALE = 10 if os.environ.get("MRTM_COLLAB_PROFILE") == "large" else 1
_SEED = os.environ.get("MRTM_COLLAB_SEED")


def _settings(examples: int):
    """Fixed examples in ``make test``; more, or other ones, on request (module doc)."""
    s = settings(max_examples=examples * _SCALE, deadline=None, database=None,
                 derandomize=_SEED is None, suppress_health_check=list(HealthCheck))
    return (lambda f: s(seed(int(_SEED))(f))) if _SEED is not None else s


@st.composite
def worlds(draw, robots=TWO, due=None):
    """Guides with their groups. A *due* world (most) splits the topics among the guides
    and gives each group at least two members, one of them (at least) interested only in
    topics another guide knows and new to them all: a transfer is due under every
    strategy. Other worlds are anything."""
    due = draw(st.booleans() | st.just(True)) if due is None else due
    people, groups, topics = {}, {}, {}
    if due:
        order = draw(st.permutations(TOPICS))
        cuts = sorted(draw(st.lists(st.integers(1, len(TOPICS) - 1), min_size=len(robots) - 1,
                                    max_size=len(robots) - 1, unique=True)))
        bounds = [0, *cuts, len(TOPICS)]
        for k, robot in enumerate(robots):
            topics[robot] = frozenset(order[bounds[k]:bounds[k + 1]]) or frozenset(order[-1:])
    else:
        for robot in robots:
            topics[robot] = draw(st.frozensets(st.sampled_from(TOPICS), max_size=3))
    for robot in robots:
        n = draw(st.integers(2 if due else 1, 3))
        groups[robot] = [f"{robot}p{i}" for i in range(n)]
        elsewhere = sorted(set().union(*(topics[r] for r in robots if r != robot))
                           - topics[robot])
        for i, pid in enumerate(groups[robot]):
            if due and i == 0 and elsewhere:
                interests = draw(st.frozensets(st.sampled_from(elsewhere), min_size=1))
                heard = frozenset()
            else:
                interests = draw(st.frozensets(st.sampled_from(TOPICS), max_size=3))
                heard = draw(st.frozensets(st.sampled_from(sorted(CONTENTS)), max_size=4))
            people[pid] = Participant(pid, interests, heard)
    return World(people, topics), groups


def build(world, groups, strategy, cost=0.0, beat_loss=False):
    cfg = GuideConfig(strategy=strategy, transfer_cost=cost, timeout=CONFIG.timeout,
                      retry=CONFIG.retry, beat=CONFIG.beat, lease=CONFIG.lease)
    net = Net(world, cfg, beat_loss=beat_loss)
    robots = sorted(groups)
    for robot in robots:
        g = net.add(robot)
        for pid in groups[robot]:
            g.admit(pid)
    net.learn_all()
    return net


def _dangerous(net) -> list[int]:
    """In-flight messages whose delivery decides a hand-over or tests an incarnation."""
    live = {(g.robot, g.inc) for g in net.guides.values()}
    out = []
    for k, (m, _) in enumerate(net.inflight):
        to = net.guides.get(m.to)
        stale = to is not None and m.to_inc not in (0, to.inc)
        if isinstance(m, (Commit, Accept, Take)) or stale or (m.sender, m.sender_inc) not in live:
            out.append(k)
    return out


#: operations, repeated by weight: deliveries dominate, as on a real network; "drive"
#: delivers the oldest exchange message, so that hand-overs get far enough to be hit
OPS = (("deliver",) * 3 + ("drive",) * 4 + ("deliver_danger",) * 2 + (
    "drop", "drop_beat", "dup", "advance", "advance", "start", "crash", "crash_on_commit",
    "restart", "partition"))


def run_faults(data, net, robots, crashes=True, partitions=True):
    partitions = partitions and data.draw(st.integers(0, 3), label="partitioned run") == 0
    net.check(MAX_DT)
    first = data.draw(st.sampled_from(robots), label="first exchange")
    net.guides[first].start(data.draw(st.sampled_from([r for r in robots if r != first])),
                            data.draw(st.sampled_from((GIVE, TAKE))))
    for _ in range(data.draw(st.integers(10, 90), label="steps")):
        op = data.draw(st.sampled_from(OPS), label="op")
        beats = [k for k, (m, _) in enumerate(net.inflight) if isinstance(m, Beat)]
        exchange = [k for k, (m, _) in enumerate(net.inflight) if not isinstance(m, Beat)]
        commits = [m for m, _ in net.inflight if isinstance(m, Commit)]
        if op == "crash_on_commit":
            op = "crash" if commits else "drive"
        if op == "drive" and exchange:
            net.deliver(exchange[0])
        elif op in ("deliver", "drop", "dup") and net.inflight:
            i = data.draw(st.integers(0, len(net.inflight) - 1), label="index")
            getattr(net, op)(i)
        elif op == "drop_beat" and beats:
            net.drop(data.draw(st.sampled_from(beats), label="beat"))
        elif op == "deliver_danger" and _dangerous(net):
            net.deliver(data.draw(st.sampled_from(_dangerous(net)), label="danger"))
        elif op == "advance":
            net.advance(data.draw(st.sampled_from(DTS), label="dt"))
        elif op == "start" and len(net.guides) >= 2:
            robot = data.draw(st.sampled_from(sorted(net.guides)), label="robot")
            peer = data.draw(st.sampled_from([r for r in robots if r != robot]), label="peer")
            net.guides[robot].start(peer, data.draw(st.sampled_from((GIVE, TAKE))))
        elif op == "crash" and crashes and len(net.guides) == len(robots) and net.rehomed():
            # one failure at a time: a guide dies once the last one's group is re-homed
            # and the others know its own (Net.known), preferably with a Commit in flight
            known = [r for r in robots if net.known(r)]
            in_flight = sorted({r for m in commits for r in (m.sender, m.to) if r in known})
            victims = in_flight if in_flight and data.draw(st.integers(0, 3)) else known
            if victims:
                net.crash(data.draw(st.sampled_from(victims), label="crash"))
        elif op == "restart" and crashes and len(net.guides) < len(robots):
            net.restart(next(r for r in robots if r not in net.guides))
        elif op == "partition" and partitions and not net.seen["partitions"]:
            net.partition(CONFIG.lease + data.draw(st.sampled_from((1.0, 3.0, 6.0))))
        net.check(MAX_DT)
    net.settle(MAX_DT)


def _count(kind, net):
    INTERLEAVINGS[f"{kind}: runs"] += 1
    INTERLEAVINGS[f"{kind}: steps checked"] += net.steps
    committed = sum(e.startswith("give") for g in [*net.guides.values(), *net.dead.values()]
                    for e in g.log)
    INTERLEAVINGS[f"{kind}: hand-overs committed"] += committed
    INTERLEAVINGS[f"{kind}: runs with a hand-over committed"] += committed > 0
    for event, n in net.seen.items():
        if event == "deliveries while settling":
            INTERLEAVINGS[f"{kind}: deliveries checked while settling"] += n
        else:
            INTERLEAVINGS[f"{kind}: runs with {event}"] += 1


@_settings(400)
@given(st.data(), worlds(), st.sampled_from(STRATEGIES), st.sampled_from((0.0, -1.0, -99.0)),
       st.booleans() | st.just(True))
def test_one_group_per_participant_through_faults(data, wg, strategy, cost, beat_loss):
    """A negative transfer cost moves participants back and forth (old messages go stale)."""
    world, groups = wg
    net = build(world, groups, strategy, cost, beat_loss)
    run_faults(data, net, TWO)
    _count("two guides, faults", net)


@_settings(100)
@given(st.data(), worlds(THREE), st.sampled_from(STRATEGIES), st.sampled_from((0.0, -1.0)))
def test_three_guides_through_loss_duplication_and_lost_beats(data, wg, strategy, cost):
    """No crash and no partition (re-homing is argued for two guides): with three, every
    hand-over is between two of them, through the same faults."""
    world, groups = wg
    net = build(world, groups, strategy, cost, beat_loss=True)
    run_faults(data, net, THREE, crashes=False, partitions=False)
    _count("three guides, loss", net)


def _expected(world, groups, starter, peer, mode, strategy):
    owner, taker = (starter, peer) if mode == GIVE else (peer, starter)

    def view(r):
        return GuideView(r, world.topics[r],
                         tuple(world.participants[p] for p in groups[r]))
    return owner, taker, choose_transfers(strategy, view(owner), view(taker), CONTENTS)


@_settings(300)
@given(st.data(), worlds(due=True), st.sampled_from(STRATEGIES), st.sampled_from(TWO),
       st.sampled_from((GIVE, TAKE)))
def test_without_faults_the_decided_transfers_happen(data, wg, strategy, starter, mode):
    world, groups = wg
    net = build(world, groups, strategy)
    peer = next(r for r in TWO if r != starter)
    owner, taker, moving = _expected(world, groups, starter, peer, mode, strategy)
    assert moving, "a due world has a transfer due both ways"
    net.guides[starter].start(peer, mode)
    ticks = 0                 # at most 2 s of delay: below the 4 s timeout
    while net.inflight:       # any order, duplicates, small delays: no loss, no crash
        i = data.draw(st.integers(0, len(net.inflight) - 1), label="index")
        if data.draw(st.booleans(), label="dup") and data.draw(st.booleans()):
            net.dup(i)
        elif ticks < 8 and data.draw(st.integers(0, 9), label="tick") == 0:
            ticks += 1
            net.advance(0.25)
        else:
            net.deliver(i)
        net.check(0.25)
    net.settle(0.25)
    assert net.faults == 0
    moved = sorted(set(net.guides[taker].roster.members()) - set(groups[taker]))
    assert moved == sorted(moving)
    assert set(net.guides[owner].roster.members()) == set(groups[owner]) - set(moving)
    assert net.guides[owner].roster.members(), "the owner keeps at least one participant"
    INTERLEAVINGS["no faults: runs"] += 1
    INTERLEAVINGS["no faults: participants moved"] += len(moving)
