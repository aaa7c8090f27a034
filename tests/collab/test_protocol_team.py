"""Property tests of the exchange among three and four guides: one group per participant
through loss, duplication, reordering, lost and late beats, rounds over several guides, one
or two crashes at any moment (restarting or not, a Commit in flight or not), admissions and
departures under way, and partitions (every guide alone, or the team cut into two sides);
the invariant (``collab_sim.Net.check``, the same code as for two guides) after every step,
settling included.

An example is a world (the guides' topics and groups, drawn as in the two-guide tests) and a
seed that drives the interleaving through a plain ``random.Random`` (fast); a failure names
its seed. ``MRTM_COLLAB_PROFILE=large`` runs ten times as many, ``MRTM_COLLAB_SEED=N`` other
ones (test_protocol_properties).
"""
from __future__ import annotations

import dataclasses
import random

from hypothesis import given
from hypothesis import strategies as st

from collab_sim import INTERLEAVINGS
from mrtm.collab import GIVE, STRATEGIES, TAKE, Commit
from mrtm.semantic.concepts import Participant
from test_protocol_properties import CONFIG, CONTENTS, MAX_DT, DTS, TOPICS, _dangerous, \
    _settings, build, worlds

THREE = ("c1", "c2", "c3")
FOUR = ("c1", "c2", "c3", "c4")

OPS = (("deliver",) * 3 + ("drive",) * 4 + ("deliver_danger",) * 2 + (
    "drop", "drop_beat", "dup", "advance", "advance", "start", "start", "crash",
    "crash_on_commit", "restart", "partition", "admit", "dismiss"))


def run_team(rng: random.Random, net, robots, crashes: int, partition: bool) -> None:
    """Up to ``crashes`` guides die (never all at once); a partition, if asked, once."""
    net.check(MAX_DT)
    died = restarts = admitted = 0
    net.guides[rng.choice(robots)].start([r for r in robots], rng.choice((GIVE, TAKE)))
    for _ in range(rng.randint(20, 110)):
        op = rng.choice(OPS)
        live = sorted(net.guides)
        exchange = [k for k, (m, _) in enumerate(net.inflight) if m.__class__.__name__
                    != "Beat"]
        commits = sorted({r for m, _ in net.inflight if isinstance(m, Commit)
                          for r in (m.sender, m.to) if r in net.guides})
        if op == "crash_on_commit":
            op = "crash" if commits else "drive"
        if op == "drive" and exchange:
            net.deliver(exchange[0])
        elif op in ("deliver", "drop", "dup") and net.inflight:
            getattr(net, op)(rng.randrange(len(net.inflight)))
        elif op == "drop_beat":
            beats = [k for k, (m, _) in enumerate(net.inflight)
                     if m.__class__.__name__ == "Beat"]
            if beats:
                net.drop(rng.choice(beats))
        elif op == "deliver_danger" and _dangerous(net):
            net.deliver(rng.choice(_dangerous(net)))
        elif op == "advance":
            net.advance(rng.choice(DTS))
        elif op == "start":
            robot = rng.choice(live)
            peers = rng.sample([r for r in robots if r != robot],
                               rng.randint(1, len(robots) - 1))
            net.guides[robot].start(peers, rng.choice((GIVE, TAKE)))
        elif op == "crash" and died < crashes and len(live) > 1:
            victims = commits if commits and rng.random() < 0.7 else live
            net.crash(rng.choice(victims))
            died += 1
        elif op == "restart" and restarts < 2 and len(live) < len(robots):
            net.restart(rng.choice([r for r in robots if r not in net.guides]))
            restarts += 1
        elif op == "partition" and partition and not net.seen["partitions"]:
            cut = list(robots)
            rng.shuffle(cut)
            k = rng.randint(0, len(cut) - 1)          # 0: every guide on its own
            sides = (set(cut[:k]), set(cut[k:])) if k else ()
            net.partition(CONFIG.lease + rng.choice((1.0, 3.0, 6.0)), sides)
        elif op == "admit" and admitted < 3:
            admitted += 1
            pid = f"new{admitted}"
            net.admit(rng.choice(live), Participant(
                pid, frozenset(rng.sample(TOPICS, rng.randint(1, 3)))))
        elif op == "dismiss":
            g = net.guides[rng.choice(live)]
            if g.roster.members():
                g.dismiss(rng.choice(g.roster.members()))
        net.check(MAX_DT)
    net.settle(MAX_DT)


def _run(wg, strategy, cost, seed, robots, crashes, partition, settle_in=False):
    world, groups = wg
    net = build(world, groups, strategy, cost, beat_loss=True)
    net.max_age = CONFIG.lease
    if settle_in:
        net.config = dataclasses.replace(net.config, settle_in=True)
        for g in net.guides.values():
            g.config = net.config
    try:
        run_team(random.Random(seed), net, robots, crashes, partition)
    except AssertionError as exc:
        raise AssertionError(f"seed {seed}: {exc}") from exc
    kind = f"{len(robots)} guides, {crashes} crash{'' if crashes == 1 else 'es'}" + (
        ", partitioned" if partition else "")
    INTERLEAVINGS[f"{kind}: runs"] += 1
    INTERLEAVINGS[f"{kind}: steps checked"] += net.steps
    INTERLEAVINGS[f"{kind}: hand-overs committed"] += sum(
        e.startswith("give") for g in [*net.guides.values(), *net.dead.values()] for e in g.log)
    INTERLEAVINGS[f"{kind}: admissions"] += net.admissions
    INTERLEAVINGS["N guides: longest re-homing wait (s)"] = max(
        INTERLEAVINGS["N guides: longest re-homing wait (s)"], round(net.longest_wait))
    for event in net.seen:
        if event != "deliveries while settling":
            INTERLEAVINGS[f"{kind}: runs with {event}"] += 1


@st.composite
def team_worlds(draw, robots):
    """Worlds of the two-guide tests' generator for three guides (most with transfers
    due); a fourth guide joins with any topics and a group of one to three."""
    world, groups = draw(worlds(robots[:3]))
    for robot in robots[3:]:
        world.topics[robot] = draw(st.frozensets(st.sampled_from(TOPICS), max_size=3))
        groups[robot] = [f"{robot}p{i}" for i in range(draw(st.integers(1, 3)))]
        for pid in groups[robot]:
            world.participants[pid] = Participant(
                pid, draw(st.frozensets(st.sampled_from(TOPICS), max_size=3)),
                draw(st.frozensets(st.sampled_from(sorted(CONTENTS)), max_size=4)))
    return world, groups


SEEDS = st.integers(0, 2 ** 32 - 1)
COSTS = st.sampled_from((0.0, -1.0))


@_settings(950)
@given(team_worlds(THREE), st.sampled_from(STRATEGIES), COSTS, SEEDS, st.integers(1, 2),
       st.booleans())
def test_three_guides_one_or_two_crashes(wg, strategy, cost, seed, crashes, settle_in):
    _run(wg, strategy, cost, seed, THREE, crashes, False, settle_in)


@_settings(700)
@given(team_worlds(FOUR), st.sampled_from(STRATEGIES), COSTS, SEEDS, st.integers(1, 2),
       st.booleans())
def test_four_guides_one_or_two_crashes(wg, strategy, cost, seed, crashes, settle_in):
    _run(wg, strategy, cost, seed, FOUR, crashes, False, settle_in)


@_settings(800)
@given(st.sampled_from((THREE, FOUR)).flatmap(
       lambda robots: st.tuples(st.just(robots), team_worlds(robots))),
       st.sampled_from(STRATEGIES), COSTS, SEEDS, st.integers(0, 2))
def test_three_or_four_guides_partitioned_and_crashing(rw, strategy, cost, seed, crashes):
    robots, wg = rw
    _run(wg, strategy, cost, seed, robots, crashes, True)
