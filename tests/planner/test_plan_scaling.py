"""plan_delivery compares only the current floor's places, and gives the plan that
comparing every place gives: random buildings, ties included, floors without lifts."""
from __future__ import annotations

from hypothesis import given, settings, strategies as st

from mrtm.planner import Floorplan, plan_delivery
from mrtm.semantic.concepts import Content, Location, Participant, Robot


class Plain:
    """The same distances without the optional ``floor`` / ``lift_distance`` /
    ``distances``: plan_delivery then compares every place."""

    def __init__(self, plan):
        self.plan = plan

    def __contains__(self, place):
        return place in self.plan

    def distance(self, a, b):
        return self.plan.distance(a, b)


@st.composite
def buildings(draw):
    floors = draw(st.integers(1, 4))
    locations, contents = [], []
    for f in range(1, floors + 1):
        if draw(st.booleans()) or f == 1:
            for e in range(draw(st.integers(1, 2))):
                locations.append(Location(f"E{f}{e}", f, float(draw(st.integers(0, 6))),
                                          0.0, "elevator"))
        for i in range(draw(st.integers(0, 12))):
            # a coarse grid: many places at equal distances, so ties are common
            oid = f"O{f}{i:02d}"
            locations.append(Location(oid, f, float(draw(st.integers(0, 5))),
                                      float(draw(st.integers(0, 3)))))
            contents.append(Content(f"c{f}{i:02d}", "t", "introduction", oid))
    start = draw(st.sampled_from([loc.id for loc in locations]))
    others = draw(st.lists(st.sampled_from([loc.id for loc in locations]), max_size=2))
    return locations, contents, start, others


@settings(max_examples=300, deadline=None)
@given(buildings(), st.sampled_from([0.0, 1.0, 10.0]))
def test_the_plan_is_the_one_comparing_every_place(building, floor_cost):
    from mrtm.planner import Coverage
    locations, contents, start, others = building
    plan = Floorplan(locations, floor_cost)
    robot = Robot("r1", topics=frozenset({"t"}), location=start)
    group = [Participant("p", frozenset({"t"}))]
    covering = [Coverage(f"g{i}", "t", where) for i, where in enumerate(others)]
    fast = plan_delivery(robot, "t", group, contents, plan, covering)
    assert fast == plan_delivery(robot, "t", group, contents, Plain(plan), covering)
    assert sorted(s.location for s in fast) == sorted({c.location for c in contents})


def test_floorplan_distances_agree_with_distance():
    locations = [Location("E1", 1, 0.0, 0.0, "elevator"), Location("A", 1, 3.0, 4.0),
                 Location("E2", 2, 1.0, 0.0, "elevator"), Location("B", 2, 1.0, 2.0),
                 Location("C", 3, 2.0, 2.0)]
    plan = Floorplan(locations)
    ids = [loc.id for loc in locations]
    for a in ids:
        assert plan.distances(a, ids) == [plan.distance(a, b) for b in ids]
    assert plan.floor("B") == 2 and plan.lift_distance("A") == 5.0
    assert plan.lift_distance("C") is None                     # floor 3 has no lift
    assert plan.distance("A", "B") == 5.0 + 10.0 + plan.lift_distance("B")
