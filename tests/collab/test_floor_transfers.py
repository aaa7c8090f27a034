"""Several guides on one floor: how often a participant is passed on.

Three or four guides share a floor for many exchange rounds; between rounds each guide tells
its group one item it has not heard on one of its topics (their knowledge grows, as on a
tour). Every guide starts a round each time (TAKE, as the tour guides do), over every other
guide at once (``start(peers)``), with ``settle_in``; the baseline is the same floor with
one pairwise exchange per peer and no ``settle_in``. Counted: hand-overs per participant.

The bound: with ``settle_in`` a participant is passed on at most once more than the number
of times it heard something new (it stays where it arrived until it has), and on a floor
where nothing new is heard, at most once. Figures are printed with the interleavings
(conftest) and kept in ``FIGURES``.
"""
from __future__ import annotations

import dataclasses
import random

from hypothesis import given
from hypothesis import strategies as st

from collab_sim import CONTENTS, INTERLEAVINGS, TOPICS, Net, World
from mrtm.collab import STRATEGIES, TAKE, GuideConfig
from mrtm.semantic.concepts import Participant
from test_protocol_properties import _settings

CFG = GuideConfig(timeout=4.0, retry=1.0, beat=1.0, lease=8.0)
ROUNDS = 12


def _floor(rng: random.Random, robots, strategy, settle_in, together, tell=True):
    """One floor; returns (transfers per participant, items heard per participant)."""
    topics = {r: frozenset(rng.sample(TOPICS, rng.randint(1, 2))) for r in robots}
    people = {}
    groups = {}
    for r in robots:
        groups[r] = [f"{r}p{i}" for i in range(rng.randint(2, 4))]
        for pid in groups[r]:
            people[pid] = Participant(pid, frozenset(rng.sample(TOPICS, rng.randint(1, 3))))
    world = World(people, topics)
    net = Net(world, dataclasses.replace(CFG, strategy=strategy, settle_in=settle_in))
    for r in robots:
        g = net.add(r)
        for pid in groups[r]:
            g.admit(pid)
    net.learn_all()
    heard = {pid: 0 for pid in people}
    for _ in range(ROUNDS):
        for r in robots:
            others = [o for o in robots if o != r]
            if together:
                net.guides[r].start(others, TAKE)
            else:
                for o in others:
                    net.guides[r].start(o, TAKE)
        while net.inflight:
            net.deliver(0)
            net.check(1.0)
        net.advance(1.0)
        if tell:
            for r, g in net.guides.items():
                for pid in g.roster.members():
                    p = world.participants[pid]
                    left = sorted(c for c, item in CONTENTS.items()
                                  if item.topic in topics[r] & p.interests
                                  and c not in p.knowledge)
                    if left:
                        world.participants[pid] = dataclasses.replace(
                            p, knowledge=p.knowledge | {left[0]})
                        heard[pid] += 1
    net.settle(1.0)
    moved = {pid: 0 for pid in people}
    for g in net.guides.values():
        for entry in g.log:
            if entry.startswith("give "):
                moved[entry.split()[1]] += 1
    return moved, heard


FIGURES: dict[str, list[float]] = {}


def _record(kind, moved):
    FIGURES.setdefault(kind, []).extend(moved.values())
    values = FIGURES[kind]
    INTERLEAVINGS[f"floor transfers per participant, {kind}: mean x100"] = round(
        100 * sum(values) / len(values))
    INTERLEAVINGS[f"floor transfers per participant, {kind}: max"] = max(values)


@_settings(60)
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from(STRATEGIES), st.sampled_from((3, 4)))
def test_on_one_floor_a_participant_is_passed_on_at_most_once_per_thing_heard(
        seed, strategy, n):
    robots = tuple(f"c{i}" for i in range(1, n + 1))
    moved, heard = _floor(random.Random(seed), robots, strategy, settle_in=True,
                          together=True)
    for pid in moved:
        assert moved[pid] <= heard[pid] + 1, (pid, moved[pid], heard[pid])
    _record(f"{strategy}, one round, settle_in", moved)
    base, _ = _floor(random.Random(seed), robots, strategy, settle_in=False, together=False)
    _record(f"{strategy}, pairwise, no settle_in (before)", base)


@_settings(60)
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from(STRATEGIES), st.sampled_from((3, 4)))
def test_where_nothing_new_is_heard_a_participant_moves_at_most_once(seed, strategy, n):
    robots = tuple(f"c{i}" for i in range(1, n + 1))
    moved, _ = _floor(random.Random(seed), robots, strategy, settle_in=True, together=True,
                      tell=False)
    assert max(moved.values()) <= 1, moved
    _record("nothing heard, one round, settle_in", moved)
    base, _ = _floor(random.Random(seed), robots, strategy, settle_in=False, together=False,
                     tell=False)
    _record("nothing heard, pairwise, no settle_in (before)", base)
