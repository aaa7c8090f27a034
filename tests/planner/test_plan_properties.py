"""Property tests (hypothesis) of topic selection, content delivery and the overlap rule."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from fractions import Fraction

from hypothesis import given, settings, strategies as st

from mrtm.planner import Coverage, content_gain, plan_delivery, replan_next, select_topic
from mrtm.planner.delivery import overlaps
from mrtm.planner.selection import remaining_content
from mrtm.semantic.concepts import INTRODUCTION, LEVELS, Content, Location, Participant, Robot

TOPICS = ["art", "food", "history", "people"]
ROBOTS = ["cobot0", "cobot1", "cobot2", "cobot3"]   # cobot1 plans; it never covers itself
THRESHOLDS = [0, 0.2, 0.5, 0.6, 0.7, 1.0]
SETTINGS = settings(max_examples=200, deadline=None)


@dataclass
class World:
    robot: Robot
    group: list[Participant]
    contents: list[Content]
    locations: dict[str, Location]
    others: list[Coverage]
    threshold: float

    def select(self, **changes):
        w = replace(self, **changes)
        return select_topic(w.robot, w.group, w.contents, w.locations, w.others,
                            detail_threshold=w.threshold)


@st.composite
def worlds(draw) -> World:
    """Small one-floor worlds; integer coordinates make distance ties common."""
    coords = st.integers(-4, 4)
    locs = [Location(f"L{i}", 1, float(draw(coords)), float(draw(coords)))
            for i in range(draw(st.integers(1, 4)))]
    where = st.sampled_from([loc.id for loc in locs])
    contents = [Content(f"c{i}", draw(st.sampled_from(TOPICS)), draw(st.sampled_from(LEVELS)),
                        draw(where)) for i in range(draw(st.integers(0, 10)))]
    heard = st.sets(st.sampled_from([c.id for c in contents])) if contents else st.just(set())
    group = [Participant(f"p{i}", frozenset(draw(st.sets(st.sampled_from(TOPICS)))),
                         frozenset(draw(heard))) for i in range(draw(st.integers(0, 5)))]
    robot = Robot("cobot1", topics=frozenset(draw(st.sets(st.sampled_from(TOPICS)))),
                  location=draw(where))
    others = [Coverage(draw(st.sampled_from(ROBOTS)), draw(st.none() | st.sampled_from(TOPICS)),
                       draw(where)) for _ in range(draw(st.integers(0, 4)))]
    return World(robot, group, contents, {loc.id: loc for loc in locs}, others,
                 draw(st.sampled_from(THRESHOLDS)))


def reference(w: World) -> str | None:
    """Fig. 7 written step by step from the spec's text, independently of the planner."""
    here = w.locations[w.robot.location]
    gains, covered, dist = {}, {}, {}
    for t in w.robot.topics:
        keen = [p for p in w.group if t in p.interests]
        left = [c for c in w.contents
                if c.topic == t and not all(c.id in p.knowledge for p in keen)]
        if not keen or not left:
            continue
        ids = {c.id for c in left}
        p = sum(1 for person in keen if not ids <= person.knowledge)
        i = sum(1 for c in left if c.level == INTRODUCTION)
        big = Fraction(p) >= Fraction(str(w.threshold)) * len(w.group)
        gains[t] = p * len(left) if big else p * i
        covered[t] = {o.robot for o in w.others if o.topic == t and o.robot != "cobot1"}
        dist[t] = min(math.hypot(here.x - w.locations[c.location].x,
                                 here.y - w.locations[c.location].y) for c in left)
    if not gains:
        return None
    best = max(gains.values())
    tied = [t for t in gains if gains[t] == best]
    free = [t for t in tied if not covered[t]]
    if free:
        pool = free
    else:
        fewest = min(len(covered[t]) for t in tied)
        pool = [t for t in tied if len(covered[t]) == fewest]
    closest = min(dist[t] for t in pool)
    return sorted(t for t in pool if dist[t] == closest)[0]


@SETTINGS
@given(worlds())
def test_selection_matches_the_spec_step_by_step(w):
    assert w.select().selected == reference(w)


@SETTINGS
@given(worlds())
def test_ranking_invariants(w):
    sel = w.select()
    rows = sel.ranking
    assert (sel.selected is None) == (rows == ())
    assert list(rows) == sorted(rows, key=lambda r: (-r.content_gain, r.topic))
    if rows:
        assert sel.score(sel.selected).content_gain == max(r.content_gain for r in rows)
    n = len(w.group)
    for r in rows:
        assert r.topic in w.robot.topics
        assert 1 <= r.participants <= n
        assert r.introduction + r.details == len(r.remaining) >= 1
        assert r.content_gain == content_gain(r.participants, r.introduction, r.details, n,
                                              w.threshold)
        assert r.participants * r.introduction <= r.content_gain
        assert r.content_gain <= r.participants * (r.introduction + r.details)
        assert "cobot1" not in r.covered_by
        assert list(r.covered_by) == sorted(set(r.covered_by))
        assert r.distance >= 0
    assert json.loads(json.dumps(sel.to_dict())) == sel.to_dict()


@SETTINGS
@given(worlds(), st.data())
def test_hearing_more_never_raises_a_gain(w, data):
    if not w.group or not w.contents:
        return
    who = data.draw(st.integers(0, len(w.group) - 1))
    what = data.draw(st.sampled_from(w.contents)).id
    group = list(w.group)
    group[who] = replace(group[who], knowledge=group[who].knowledge | {what})
    before = {r.topic: r.content_gain for r in w.select().ranking}
    after = {r.topic: r.content_gain for r in w.select(group=group).ranking}
    assert set(after) <= set(before)
    assert all(after[t] <= before[t] for t in after)


@SETTINGS
@given(worlds())
def test_input_order_does_not_matter(w):
    flipped = w.select(group=w.group[::-1], contents=w.contents[::-1], others=w.others[::-1])
    assert flipped == w.select()


@SETTINGS
@given(worlds(), st.sampled_from(TOPICS), st.sampled_from(["cobot0", "cobot2", "cobot9"]))
def test_covering_another_topic_keeps_the_selection(w, topic, robot):
    chosen = w.select().selected
    if chosen is None or topic == chosen:
        return
    more = w.others + [Coverage(robot, topic, None)]
    assert w.select(others=more).selected == chosen


@SETTINGS
@given(worlds(), st.sampled_from(TOPICS))
def test_delivery_plan_tells_what_is_left_once(w, topic):
    stops = plan_delivery(w.robot, topic, w.group, w.contents, w.locations, w.others,
                          detail_threshold=w.threshold)
    keen = [p for p in w.group if topic in p.interests]
    left = {c.id: c for c in remaining_content(topic, keen, w.contents)}
    told = [cid for s in stops for cid in s.contents]
    assert len(told) == len(set(told)) and set(told) <= set(left)
    assert {c for c in left if left[c].level == INTRODUCTION} <= set(told)
    assert len({s.location for s in stops}) == len(stops)
    for s in stops:
        assert all(left[c].location == s.location for c in s.contents)
        assert s.with_details == any(left[c].level != INTRODUCTION for c in s.contents)
    # nearest-next after the first stop
    spot = lambda a, b: w.locations[a].distance(w.locations[b])   # noqa: E731
    for k in range(1, len(stops)):
        rest = [s.location for s in stops[k:]]
        assert spot(stops[k - 1].location, stops[k].location) == min(
            spot(stops[k - 1].location, r) for r in rest)
    guides = [w.locations[o.location] for o in w.others
              if o.topic == topic and o.robot != "cobot1"]
    if stops and guides:
        far = lambda s: min(g.distance(w.locations[s]) for g in guides)   # noqa: E731
        assert far(stops[0].location) == max(far(s.location) for s in stops)
    elif stops:
        assert spot(w.robot.location, stops[0].location) == min(
            spot(w.robot.location, s.location) for s in stops)


@SETTINGS
@given(worlds(), st.data())
def test_overlap_rule(w, data):
    ids = list(w.locations)
    route = data.draw(st.lists(st.sampled_from(ids), min_size=1, max_size=4, unique=True))
    me = data.draw(st.sampled_from(ROBOTS))
    announced = data.draw(st.dictionaries(st.sampled_from(ROBOTS),
                                          st.none() | st.sampled_from(ids), max_size=4))
    radius = data.draw(st.sampled_from([0.0, 1.5]))
    nxt = replan_next(me, w.robot.location, route, announced, w.locations, radius=radius)
    lower = [p for r, p in announced.items() if r < me]
    clash = lambda s: any(overlaps(s, p, w.locations, radius) for p in lower)   # noqa: E731
    if not clash(route[0]):
        assert nxt == route[0]                 # nothing to yield to: keep the path
    elif nxt is None:
        assert all(clash(s) for s in route)    # nowhere free: wait
    else:
        assert nxt in route and not clash(nxt)
    if me == min(ROBOTS):
        assert nxt == route[0]                 # the lowest id always keeps its path
