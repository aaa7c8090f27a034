"""Property tests (hypothesis) of topic selection, content delivery and the overlap rule."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from fractions import Fraction

import pytest
from hypothesis import event, given, settings, strategies as st

from mrtm.planner import Coverage, Selection, plan_delivery, replan_next, select_topic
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


@st.composite
def selecting_worlds(draw) -> World:
    """Worlds where the robot has something to tell, and topics often tie: each topic's
    content has one of few shapes (1-2 introductions, 0-1 details, at few places), most
    participants care for every topic and know nothing yet, other robots often cover
    some topics."""
    coords = st.integers(-3, 3)
    locs = [Location(f"L{i}", 1, float(draw(coords)), float(draw(coords)))
            for i in range(draw(st.integers(1, 3)))]
    where = st.sampled_from([loc.id for loc in locs])
    topics = draw(st.lists(st.sampled_from(TOPICS), min_size=2, max_size=4, unique=True))
    contents, n = [], 0
    for t in topics:
        intro, details = draw(st.integers(1, 2)), draw(st.integers(0, 1))
        for level, count in ((INTRODUCTION, intro), (LEVELS[1], details)):
            for _ in range(count):
                contents.append(Content(f"c{n}", t, level, draw(where)))
                n += 1
    ids = [c.id for c in contents]
    group = []
    for i in range(draw(st.integers(1, 5))):
        interests = draw(st.just(set(topics)) | st.sets(st.sampled_from(topics), min_size=1))
        heard = draw(st.just(set()) | st.sets(st.sampled_from(ids), max_size=2))
        group.append(Participant(f"p{i}", frozenset(interests), frozenset(heard)))
    robot = Robot("cobot1", topics=frozenset(topics), location=draw(where))
    others = [Coverage(draw(st.sampled_from(ROBOTS)), draw(st.sampled_from(topics)),
                       draw(where)) for _ in range(draw(st.integers(0, 3)))]
    w = World(robot, group, contents, {loc.id: loc for loc in locs}, others,
              draw(st.sampled_from(THRESHOLDS)))
    # someone interested has not heard everything of a topic the robot knows
    if not any(t in p.interests and not all(c.id in p.knowledge for c in contents
                                            if c.topic == t) for p in group for t in topics):
        group[0] = replace(group[0], knowledge=frozenset())
    return w


def reference(w: World) -> tuple[str | None, list[dict]]:
    """Fig. 7 and Eq. (1) written step by step from the paper and the spec's text, without
    the planner: the selected topic and the whole ranking, as mrtm-plan prints it."""
    here = w.locations[w.robot.location]
    rows = []
    for t in sorted(w.robot.topics):                 # 1. the robot's topics ...
        keen = [p for p in w.group if t in p.interests]
        if not keen:                                 # ... that interest a participant
            continue
        # 2. minus what the interested participants have all heard: R(t)
        left = [c for c in w.contents
                if c.topic == t and not all(c.id in p.knowledge for p in keen)]
        if not left:
            continue
        ids = {c.id for c in left}
        p = sum(1 for person in keen if not ids <= person.knowledge)      # 2a
        i = sum(1 for c in left if c.level == INTRODUCTION)               # 2b
        d = len(left) - i
        # 3. Eq. (1): details count when P >= threshold x the group (50% in the paper)
        big = Fraction(p) >= Fraction(str(w.threshold)) * len(w.group)
        cg = p * (i + d) if big else p * i
        covered = sorted({o.robot for o in w.others if o.topic == t and o.robot != "cobot1"})
        dist = min(math.hypot(here.x - w.locations[c.location].x,
                              here.y - w.locations[c.location].y) for c in left)
        rows.append({"topic": t, "content_gain": cg, "participants": p, "introduction": i,
                     "details": d, "covered_by": covered, "distance": dist})
    rows.sort(key=lambda r: -r["content_gain"])      # stable: names stay in order
    if not rows:
        return None, []
    best = rows[0]["content_gain"]
    tied = [r for r in rows if r["content_gain"] == best]
    free = [r for r in tied if not r["covered_by"]]   # 4. common and not-common topics
    if free:                                          # 6. not common: the closest
        pool = free
    else:                                             # 5. all common: fewest robots
        fewest = min(len(r["covered_by"]) for r in tied)
        pool = [r for r in tied if len(r["covered_by"]) == fewest]
    closest = min(r["distance"] for r in pool)
    return sorted(r["topic"] for r in pool if r["distance"] == closest)[0], rows  # 7.


def _check_against_reference(w: World) -> Selection:
    sel = w.select()
    selected, rows = reference(w)
    got = sel.to_dict()
    assert got["robot"] == w.robot.id and got["selected"] == selected
    assert [{**r, "distance": pytest.approx(r["distance"])} for r in rows] == got["ranking"]
    return sel


@SETTINGS
@given(worlds())
def test_selection_and_ranking_match_the_paper_step_by_step(w):
    _check_against_reference(w)


@SETTINGS
@given(selecting_worlds())
def test_worlds_that_select_and_tie_match_the_paper_step_by_step(w):
    sel = _check_against_reference(w)
    assert sel.selected is not None
    tied = [r for r in sel.ranking if r.content_gain == sel.ranking[0].content_gain]
    if len(tied) > 1:
        event("tie on the best ContentGain")
        if len({len(r.covered_by) for r in tied}) > 1 or any(r.covered_by for r in tied):
            event("tie broken by coverage")


def test_the_world_generators_select_and_tie():
    """The property tests above run where it matters: every world of selecting_worlds
    selects something, and a good share tie on the best ContentGain."""
    seen = []

    @settings(max_examples=300, database=None, derandomize=True)
    @given(selecting_worlds())
    def collect(w):
        seen.append(reference(w))

    collect()
    assert len(seen) == 300 and all(selected is not None for selected, _ in seen)
    ties = [rows for _, rows in seen
            if sum(r["content_gain"] == rows[0]["content_gain"] for r in rows) > 1]
    assert len(ties) >= 60, len(ties)
    assert sum(1 for rows in ties if any(r["covered_by"] for r in rows)) >= 20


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
        assert r.participants * r.introduction <= r.content_gain
        assert r.content_gain <= r.participants * (r.introduction + r.details)
        assert len(r.interested) == r.participants
        assert "cobot1" not in r.covered_by
        assert list(r.covered_by) == sorted(set(r.covered_by))
        assert r.distance >= 0
    assert json.loads(json.dumps(sel.to_dict())) == sel.to_dict()
    assert sel.score("no-such-topic") is None


@SETTINGS
@given(selecting_worlds(), st.data())
def test_hearing_more_never_raises_a_gain(w, data):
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
@given(selecting_worlds(), st.sampled_from(["cobot0", "cobot2", "cobot9"]), st.data())
def test_covering_another_topic_keeps_the_selection(w, robot, data):
    chosen = w.select().selected
    assert chosen is not None
    others = sorted(set(TOPICS) - {chosen})
    topic = data.draw(st.sampled_from(others))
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
