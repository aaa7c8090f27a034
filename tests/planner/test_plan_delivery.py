"""Content delivery within a topic, the overlap rule and distances, example by example."""
from __future__ import annotations

import math

import pytest

from mrtm.planner import (Coverage, Floorplan, PlannerError, overlaps, plan_delivery,
                          replan_next, select_topic)
from mrtm.semantic.concepts import Content, Location, Participant, Robot

ROW = {f"S{i}": Location(f"S{i}", 1, float(i), 0.0) for i in range(6)}   # S0 .. S5 on a line


def intro(cid, where, topic="t"):
    return Content(cid, topic, "introduction", where)


def detail(cid, where, topic="t"):
    return Content(cid, topic, "details", where)


def robot(at="S0", rid="cobot1"):
    return Robot(rid, topics=frozenset({"t"}), location=at)


def group(n_keen: int, n_other: int = 0, heard=frozenset()):
    return ([Participant(f"k{i}", frozenset({"t"}), frozenset(heard)) for i in range(n_keen)]
            + [Participant(f"o{i}", frozenset({"x"})) for i in range(n_other)])


CONTENT = [intro("i2", "S2"), detail("d2", "S2"), intro("i4", "S4"), detail("d4", "S4"),
           intro("i5", "S5")]


def test_not_shared_topic_goes_nearest_first_then_nearest_next():
    stops = plan_delivery(robot("S3"), "t", group(2), CONTENT, ROW)
    assert [s.location for s in stops] == ["S2", "S4", "S5"]  # S2 and S4 tie at 1: id order
    assert stops[0].contents == ("i2", "d2") and stops[0].with_details


def test_details_only_when_threshold_share_is_interested():
    half = plan_delivery(robot(), "t", group(2, 2), CONTENT, ROW)        # 2 of 4 = 50%
    assert all(s.with_details for s in half if s.location != "S5")
    below = plan_delivery(robot(), "t", group(1, 2), CONTENT, ROW)       # 1 of 3
    assert [s.contents for s in below] == [("i2",), ("i4",), ("i5",)]
    strict = plan_delivery(robot(), "t", group(2, 2), CONTENT, ROW, detail_threshold=0.75)
    assert not any(s.with_details for s in strict)


def test_details_heard_by_the_keen_do_not_count_at_that_stop():
    people = [Participant("a", frozenset({"t"}), frozenset({"d2"})),
              Participant("b", frozenset({"t"}))]
    stops = {s.location: s for s in plan_delivery(robot(), "t", people, CONTENT, ROW)}
    assert stops["S2"].contents == ("i2", "d2")        # b still needs d2: 1 of 2 = 50%
    people[1] = Participant("b", frozenset({"t"}), frozenset({"d2"}))
    stops = {s.location: s for s in plan_delivery(robot(), "t", people, CONTENT, ROW)}
    assert stops["S2"].contents == ("i2",)             # heard by everyone: R(t) lacks it


def test_stop_with_nothing_to_tell_is_left_out():
    only_details = [detail("d1", "S1"), intro("i3", "S3")]
    stops = plan_delivery(robot(), "t", group(1, 3), only_details, ROW)   # 1 of 4: no details
    assert [s.location for s in stops] == ["S3"]


def test_shared_topic_starts_farthest_from_the_other_guides():
    others = [Coverage("cobot2", "t", "S5"), Coverage("cobot3", "other", "S0")]
    stops = plan_delivery(robot("S4"), "t", group(2), CONTENT, ROW, others)
    assert [s.location for s in stops] == ["S2", "S4", "S5"]
    two = [Coverage("cobot3", "t", "S0"), Coverage("cobot4", "t", "S1")]
    stops = plan_delivery(robot("S0"), "t", group(2), CONTENT, ROW, two)
    assert [s.location for s in stops] == ["S5", "S4", "S2"]


def test_farthest_start_tie_goes_to_the_stop_nearer_the_robot():
    # guides at S5 and S1: S2 and S4 are both 1 from the nearest guide
    others = [Coverage("cobot2", "t", "S5"), Coverage("cobot4", "t", "S1")]
    assert plan_delivery(robot("S0"), "t", group(2), CONTENT, ROW, others)[0].location == "S2"
    assert plan_delivery(robot("S5"), "t", group(2), CONTENT, ROW, others)[0].location == "S4"


def test_shared_topic_guide_without_known_location_is_ignored():
    others = [Coverage("cobot2", "t", None), Coverage("cobot3", "t", "Elsewhere")]
    stops = plan_delivery(robot("S5"), "t", group(2), CONTENT, ROW, others)
    assert [s.location for s in stops] == ["S5", "S4", "S2"]


def test_nothing_left_gives_an_empty_plan():
    assert plan_delivery(robot(), "t", group(2, heard={"i2", "d2", "i4", "d4", "i5"}),
                         CONTENT, ROW) == ()
    assert plan_delivery(robot(), "nobody-likes-this", group(2), CONTENT, ROW) == ()


def test_robot_without_location_is_an_error():
    with pytest.raises(PlannerError, match="no location"):
        plan_delivery(Robot("cobot1"), "t", group(1), CONTENT, ROW)
    with pytest.raises(PlannerError, match="no location"):
        select_topic(Robot("cobot1", topics=frozenset({"t"})), group(1), CONTENT, ROW)


def test_content_on_unknown_location_is_an_error():
    with pytest.raises(PlannerError, match="unknown location 'Mars'"):
        select_topic(robot(), group(1), [intro("m", "Mars")], ROW)


# --- the overlap rule ---------------------------------------------------------------------

def test_lower_id_keeps_its_path():
    assert replan_next("cobot1", "S0", ["S2", "S4"], {"cobot2": "S2"}, ROW) == "S2"


def test_higher_id_replans_to_the_nearest_free_point():
    assert replan_next("cobot2", "S3", ["S2", "S5", "S4"], {"cobot1": "S2"}, ROW) == "S4"


def test_string_order_of_ids():
    # "cobot10" < "cobot2" as strings: cobot10 keeps, cobot2 yields
    assert replan_next("cobot10", "S0", ["S2", "S4"], {"cobot2": "S2"}, ROW) == "S2"
    assert replan_next("cobot2", "S0", ["S2", "S4"], {"cobot10": "S2"}, ROW) == "S4"


def test_replan_prefers_points_nobody_announced():
    announced = {"cobot1": "S2", "cobot3": "S3"}
    assert replan_next("cobot2", "S2", ["S2", "S3", "S5"], announced, ROW) == "S5"
    # only a point a higher id announced is left: take it, that robot yields in turn
    assert replan_next("cobot2", "S2", ["S2", "S3"], announced, ROW) == "S3"


def test_no_free_point_means_wait():
    assert replan_next("cobot2", "S0", ["S2"], {"cobot1": "S2"}, ROW) is None
    assert replan_next("cobot2", "S0", [], {}, ROW) is None


def test_overlap_radius_and_floors():
    plan = Floorplan(list(ROW.values()) + [Location("U1", 2, 1.0, 0.0)])
    assert replan_next("cobot2", "S0", ["S1", "S4"], {"cobot1": "S2"}, plan) == "S1"
    assert replan_next("cobot2", "S0", ["S1", "S4"], {"cobot1": "S2"}, plan,
                       radius=1.0) == "S4"
    assert not overlaps("S1", "U1", plan, radius=5.0)      # other floor: never in the way
    assert overlaps("X", "X", plan) and not overlaps(None, "S1", plan)


def test_own_and_silent_robots_are_ignored():
    assert replan_next("cobot2", "S0", ["S2", "S4"],
                       {"cobot2": "S2", "cobot1": None}, ROW) == "S2"


# --- distances ----------------------------------------------------------------------------

def test_same_floor_distance_is_euclidean():
    plan = Floorplan([Location("a", 3, 1.0, 2.0), Location("b", 3, 4.0, 6.0)])
    assert plan.distance("a", "b") == plan.distance("b", "a") == 5.0


def test_cross_floor_distance_goes_through_the_nearest_elevators():
    plan = Floorplan([Location("a", 1, 0.0, 0.0), Location("b", 4, 10.0, 0.0),
                      Location("e1", 1, 3.0, 4.0, "elevator"),
                      Location("e1far", 1, 30.0, 40.0, "elevator"),
                      Location("e4", 4, 10.0, 2.0, "elevator")], floor_cost=7.0)
    assert plan.distance("a", "b") == 5.0 + 3 * 7.0 + 2.0
    assert plan.distance("b", "a") == plan.distance("a", "b")


def test_cross_floor_without_elevators_falls_back_to_plan_distance():
    plan = Floorplan([Location("a", 1, 0.0, 0.0), Location("b", 2, 3.0, 4.0)], floor_cost=10)
    assert plan.distance("a", "b") == 5.0 + 10.0
    assert math.isclose(Floorplan(plan.locations).distance("a", "b"), 15.0)
    with pytest.raises(PlannerError, match="unknown location 'c'"):
        plan.distance("a", "c")


def test_any_distances_object_can_stand_in_for_the_floorplan():
    """A building graph (anything with ``in`` and ``distance``) works too."""
    class Corridor:
        def __contains__(self, place):
            return place in ROW

        def distance(self, a, b):        # a detour makes S2 farther than S4 from S0
            return {("S0", "S2"): 9.0}.get((a, b), ROW[a].distance(ROW[b]))

    sel = select_topic(robot(), group(2), CONTENT, Corridor())
    assert sel.score("t").distance == 4.0
    stops = plan_delivery(robot(), "t", group(2), CONTENT, Corridor())
    assert [s.location for s in stops] == ["S4", "S5", "S2"]


# --- what the mutation run found untested -------------------------------------------------

TWO_FLOORS = {"O": Location("O", 1, 0.0, 0.0), "N": Location("N", 1, 9.0, 0.0),
              "U": Location("U", 2, 0.0, 0.0)}          # no elevators: plan + floor cost


def test_the_floor_cost_given_is_the_one_used():
    bot = Robot("cobot1", topics=frozenset({"t", "u"}), location="O")
    contents = [intro("up", "U", "u"), intro("near", "N", "t")]
    people = [Participant("p", frozenset({"t", "u"}))]
    cheap = select_topic(bot, people, contents, TWO_FLOORS, floor_cost=1.0)
    dear = select_topic(bot, people, contents, TWO_FLOORS)          # FLOOR_COST = 10
    assert cheap.score("u").distance == 1.0 and dear.score("u").distance == 10.0
    assert (cheap.selected, dear.selected) == ("u", "t")
    stops = plan_delivery(bot, "t", people, contents + [intro("up2", "U", "t")], TWO_FLOORS,
                          floor_cost=1.0)
    assert [s.location for s in stops] == ["U", "N"]              # 1 m up, then 9.06 m
    assert [s.location for s in plan_delivery(
        bot, "t", people, contents + [intro("up2", "U", "t")], TWO_FLOORS)] == ["N", "U"]
    # the overlap rule measures with it too: the nearest free point from O
    assert replan_next("cobot2", "O", ["O", "N", "U"], {"cobot1": "O"}, TWO_FLOORS,
                       floor_cost=1.0) == "U"
    assert replan_next("cobot2", "O", ["O", "N", "U"], {"cobot1": "O"}, TWO_FLOORS) == "N"


def test_a_selection_names_its_robot():
    bot = Robot("cobot7", topics=frozenset({"t"}), location="S0")
    people = [Participant("p", frozenset({"t"}))]
    sel = select_topic(bot, people, [intro("i", "S1")], ROW)
    assert sel.robot == "cobot7" and sel.to_dict()["robot"] == "cobot7"
    none = select_topic(bot, people, [], ROW)
    assert none.to_dict() == {"robot": "cobot7", "selected": None, "ranking": []}


def test_coverage_of_a_robot_concept():
    bot = Robot("cobot2", location="S3", current_topic="art")
    assert Coverage.of(bot) == Coverage("cobot2", "art", "S3")


def test_overlaps_needs_both_points_and_a_radius_for_nearby():
    assert not overlaps("S1", None, ROW) and not overlaps(None, None, ROW)
    assert overlaps("S1", "S1", ROW) and not overlaps("S1", "S2", ROW)    # radius 0
    assert overlaps("S1", "S2", ROW, radius=1.0) and not overlaps("S1", "S3", ROW, radius=1.0)
    assert not overlaps("S1", "S2", ROW, radius=0.0)
    assert not overlaps("S1", "ZZ", ROW, radius=9.0) and not overlaps("ZZ", "S1", ROW, 9.0)


def test_replanning_prefers_points_no_higher_id_is_near():
    # cobot2 yields to cobot1 at S0; S2 is within 1 m of cobot3's S1, S4 of nobody's
    route, announced = ["S0", "S2", "S4"], {"cobot1": "S0", "cobot3": "S1"}
    assert replan_next("cobot2", "S1", route, announced, ROW, radius=0.5) == "S2"
    assert replan_next("cobot2", "S1", route, announced, ROW, radius=1.0) == "S4"
    # only higher ids count, not its own announced point nor a lower id's
    assert replan_next("cobot2", "S2", ["S2", "S1", "S5"], {"cobot1": "S2", "cobot2": "S1"},
                       ROW) == "S1"


def test_told_items_are_what_the_plan_tells():
    people = group(1, 2)                       # 1 of 3 keen: details not told
    stops = plan_delivery(robot(), "t", people, CONTENT, ROW)
    from mrtm.planner import told_items
    told = told_items("t", people, CONTENT)
    assert told == {c for s in stops for c in s.contents} == {"i2", "i4", "i5"}
    assert told_items("t", group(3), CONTENT) == {"i2", "d2", "i4", "d4", "i5"}
    assert told_items("t", group(1, 2), CONTENT, detail_threshold=0.3) == \
        {"i2", "d2", "i4", "d4", "i5"}
    assert told_items("x", people, CONTENT) == frozenset()


def test_without_a_radius_only_the_same_place_overlaps():
    twins = {"A": Location("A", 1, 2.0, 2.0), "B": Location("B", 1, 2.0, 2.0)}  # one spot
    assert not overlaps("A", "B", twins) and not overlaps("A", "B", twins, radius=0.0)
    assert overlaps("A", "B", twins, radius=0.1)
