"""Property tests of the exchange protocol: one group per participant, through loss,
duplication, reordering, delays and a guide crashing (restarting or not) mid-exchange."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from collab_sim import CONTENTS, INTERLEAVINGS, TOPICS, Net, World
from mrtm.collab import GIVE, STRATEGIES, TAKE, GuideConfig, GuideView, choose_transfers
from mrtm.semantic.concepts import Participant

CONFIG = GuideConfig(timeout=4.0, retry=1.0, beat=1.0, lease=8.0)
DTS = (0.25, 0.5, 1.0, 2.0, 3.0)
ROBOTS = ("c1", "c2")

topic_sets = st.frozensets(st.sampled_from(TOPICS), max_size=3)
knowledge = st.frozensets(st.sampled_from(sorted(CONTENTS)), max_size=4)


@st.composite
def worlds(draw):
    sizes = draw(st.tuples(st.integers(1, 3), st.integers(1, 3)))
    people, groups = {}, {}
    for robot, n in zip(ROBOTS, sizes):
        groups[robot] = [f"{robot}p{i}" for i in range(n)]
        for pid in groups[robot]:
            people[pid] = Participant(pid, draw(topic_sets), draw(knowledge))
    topics = {r: draw(topic_sets) for r in ROBOTS}
    return World(people, topics), groups


def build(world, groups, strategy, cost=0.0):
    net = Net(world, GuideConfig(strategy=strategy, transfer_cost=cost, timeout=CONFIG.timeout,
                                 retry=CONFIG.retry, beat=CONFIG.beat, lease=CONFIG.lease))
    for robot in ROBOTS:
        g = net.add(robot)
        for pid in groups[robot]:
            g.admit(pid)
    for robot in ROBOTS:
        for other in ROBOTS:
            if other != robot:
                net.guides[robot].learn(other, 1, net.guides[other].roster.holdings())
    return net


OPS = ("deliver",) * 6 + ("drop", "dup", "advance", "advance", "start", "crash", "restart")


@settings(max_examples=500, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data(), worlds(), st.sampled_from(STRATEGIES), st.sampled_from((0.0, -1.0, -99.0)))
def test_one_group_per_participant_through_faults(data, wg, strategy, cost):
    """A negative transfer cost moves participants back and forth (old messages go stale)."""
    world, groups = wg
    net = build(world, groups, strategy, cost)
    net.check(max(DTS))
    crashed = restarted = None
    for _ in range(data.draw(st.integers(10, 80), label="steps")):
        op = data.draw(st.sampled_from(OPS), label="op")
        if op in ("deliver", "drop", "dup") and net.inflight:
            i = data.draw(st.integers(0, len(net.inflight) - 1), label="index")
            getattr(net, op)(i)
        elif op == "advance":
            net.advance(data.draw(st.sampled_from(DTS), label="dt"))
        elif op == "start" and net.guides:
            robot = data.draw(st.sampled_from(sorted(net.guides)), label="robot")
            other = next(r for r in ROBOTS if r != robot)
            net.guides[robot].start(other, data.draw(st.sampled_from((GIVE, TAKE))))
        elif op == "crash" and crashed is None:
            crashed = data.draw(st.sampled_from(ROBOTS), label="crash")
            net.crash(crashed)
        elif op == "restart" and crashed is not None and restarted is None:
            restarted = crashed
            net.restart(crashed, 2)
        net.check(max(DTS))
    net.settle()
    net.check(max(DTS))
    for pid in world.participants:
        held = [g.robot for g in net.guides.values() if pid in g.roster]
        assert len(held) == 1, f"{pid} held by {held} after settling"
    INTERLEAVINGS["faults: loss, duplication, reordering, delay, crash/restart"] += 1
    INTERLEAVINGS["faults: steps checked"] += net.steps
    INTERLEAVINGS["faults: hand-overs committed"] += sum(
        e.startswith("give") for g in [*net.guides.values(), *net.dead.values()] for e in g.log)
    if crashed:
        INTERLEAVINGS["faults: runs with a crash"] += 1


def _expected(world, groups, starter, mode, strategy):
    other = next(r for r in ROBOTS if r != starter)
    owner, peer = (starter, other) if mode == GIVE else (other, starter)

    def view(r):
        return GuideView(r, world.topics[r],
                         tuple(world.participants[p] for p in groups[r]))
    return owner, peer, choose_transfers(strategy, view(owner), view(peer), CONTENTS)


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.data(), worlds(), st.sampled_from(STRATEGIES), st.sampled_from(ROBOTS),
       st.sampled_from((GIVE, TAKE)))
def test_without_faults_the_decided_transfers_happen(data, wg, strategy, starter, mode):
    world, groups = wg
    net = build(world, groups, strategy)
    owner, peer, moving = _expected(world, groups, starter, mode, strategy)
    net.guides[starter].start(next(r for r in ROBOTS if r != starter), mode)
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
    net.settle()
    assert net.faults == 0
    moved = sorted(set(net.guides[peer].roster.members()) - set(groups[peer]))
    assert moved == sorted(moving)
    assert set(net.guides[owner].roster.members()) == set(groups[owner]) - set(moving)
    assert net.guides[owner].roster.members(), "the owner keeps at least one participant"
    INTERLEAVINGS["no faults: reordering and duplication"] += 1
    INTERLEAVINGS["no faults: participants moved"] += len(moving)
