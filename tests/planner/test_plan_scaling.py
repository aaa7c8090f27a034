"""plan_delivery compares only the current floor's places, and gives the plan that
comparing every place gives: random buildings, ties included, floors without lifts."""
from __future__ import annotations

from hypothesis import example, given, settings, strategies as st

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


class Only(Plain):
    """The same distances offering only some of the optional methods."""

    def __init__(self, plan, *offered):
        super().__init__(plan)
        for name in offered:
            setattr(self, name, getattr(plan, name))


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


def _loc(lid, floor, x, y=0.0, kind="office"):
    return Location(lid, floor, x, y, kind)


@settings(max_examples=300, deadline=None)
@given(buildings(), st.sampled_from([0.0, 1.0, 10.0]))
# found by the mutation run: a floor left and come back to, its nearest-to-the-lift
# places visited first and last (the queue's head is skipped forward, never back)
@example(([_loc("E10", 1, 0, kind="elevator"), _loc("O100", 1, 0), _loc("O101", 1, 0),
           _loc("O102", 1, 0), _loc("E20", 2, 2, kind="elevator"), _loc("O200", 2, 0),
           _loc("O201", 2, 1, 2), _loc("O202", 2, 3, 2), _loc("O203", 2, 3),
           _loc("O204", 2, 0)],
          [Content(f"c{i}", "t", "introduction", o) for i, o in enumerate(
              ("O100", "O101", "O102", "O200", "O201", "O202", "O203", "O204"))],
          "E10", ["E10"]), 0.0)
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


def _plan_of(places, start, floor_cost=10.0):
    contents = [Content(f"c-{loc.id}", "t", "introduction", loc.id) for loc in places
                if loc.kind == "office"]
    robot = Robot("r1", topics=frozenset({"t"}), location=start)
    return lambda distances: [s.location for s in plan_delivery(
        robot, "t", [Participant("p", frozenset({"t"}))], contents, distances)], \
        Floorplan(places, floor_cost)


def test_a_building_offering_some_of_the_optional_methods_is_planned_alike():
    plan_on, plan = _plan_of([_loc("E1", 1, 0, kind="elevator"), _loc("A", 1, 3),
                              _loc("E2", 2, 0, kind="elevator"), _loc("B", 2, 1),
                              _loc("C", 2, 2, 2), _loc("D", 3, 5)], "A")
    expected = ["A", "B", "C", "D"]
    assert plan_on(plan) == expected
    for offered in ((), ("floor",), ("lift_distance",), ("distances",),
                    ("floor", "distances"), ("lift_distance", "distances")):
        assert plan_on(Only(plan, *offered)) == expected, offered


def test_with_a_free_ride_another_floors_place_at_its_lift_ties_and_the_id_decides():
    # from E2, O2 on this floor and O1 beside floor 1's lift are both 0 away
    plan_on, plan = _plan_of([_loc("E1", 1, 0, kind="elevator"), _loc("O1", 1, 0),
                              _loc("E2", 2, 0, kind="elevator"), _loc("O2", 2, 0)], "E2",
                             floor_cost=0.0)
    assert plan_on(plan) == plan_on(Plain(plan)) == ["O1", "O2"]


def test_places_a_rounding_apart_from_the_lift_tie_as_comparing_every_place_ties_them():
    # B is 5.0 from floor 2's lift, A one ulp more: from floor 1 both are 5 + 10 + 5.0
    # after rounding, so A (the smaller id) is nearer, as the plain comparison finds
    far = 5.000000000000001
    plan_on, plan = _plan_of([_loc("E1", 1, 0, kind="elevator"), _loc("S", 1, 5),
                              _loc("E2", 2, 0, kind="elevator"), _loc("B", 2, 5.0),
                              _loc("A", 2, far)], "S")
    assert plan.lift_distance("A") > plan.lift_distance("B")
    assert plan.distance("S", "A") == plan.distance("S", "B")
    assert plan_on(plan) == plan_on(Plain(plan)) == ["S", "A", "B"]
