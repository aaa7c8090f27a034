"""Every step, tie rule and boundary of docs/scenario.md, through mrtm-plan."""
from __future__ import annotations

import pytest

from planner_helpers import base_scenario, items


def people(n: int, interests: list[str], knowledge: list[str] = ()) -> list[dict]:
    return [{"id": f"p{i}", "interests": list(interests), "knowledge": list(knowledge)}
            for i in range(n)]


def two_topics(where_a="A", where_b="B", gain=(2, 2)) -> dict:
    """Topics ta and tb with equal CG by default (1 participant each of a group of 4)."""
    data = base_scenario()
    data["topics"] = ["ta", "tb"]
    data["contents"] = items("ta", where_a, gain[0]) + items("tb", where_b, gain[1])
    data["participants"] = people(1, ["ta", "tb"]) + [
        {"id": f"q{i}", "interests": []} for i in range(3)]
    return data


def cover(data: dict, *pairs: tuple[str, str]) -> dict:
    data["other_robots"] = [{"id": r, "topic": t, "location": "O"} for r, t in pairs]
    return data


# --- Eq. (1) and its threshold ----------------------------------------------------------

@pytest.mark.parametrize("group,interested,threshold,expected", [
    (4, 2, 0.5, 2 * (3 + 2)),      # exactly 50%: details count
    (4, 1, 0.5, 1 * 3),            # below: P x I
    (5, 3, 0.5, 3 * (3 + 2)),      # 3 >= 2.5
    (5, 2, 0.5, 2 * 3),            # 2 < 2.5
    (10, 7, 0.7, 7 * (3 + 2)),     # 7 >= 0.7 x 10 exactly (7.000000000000001 in floats)
    (10, 6, 0.7, 6 * 3),
    (3, 3, 1.0, 3 * (3 + 2)),      # everybody
    (3, 2, 1.0, 2 * 3),
    (3, 1, 0.0, 1 * (3 + 2)),      # threshold 0: always details
])
def test_content_gain_threshold(plan_file, group, interested, threshold, expected):
    data = base_scenario()
    data["topics"] = ["t"]
    data["detail_threshold"] = threshold
    data["contents"] = items("t", "A", 3, 2)
    data["participants"] = people(interested, ["t"]) + [
        {"id": f"x{i}", "interests": ["other"]} for i in range(group - interested)]
    run = plan_file(data)
    assert run.status == 0, run.stderr
    row = run.row("t")
    assert (row["participants"], row["introduction"], row["details"]) == (interested, 3, 2)
    assert row["content_gain"] == expected
    assert run.json["selected"] == "t"


def test_default_threshold_is_half(plan_file):
    data = base_scenario()
    data["topics"] = ["t"]
    data["contents"] = items("t", "A", 1, 1)
    data["participants"] = people(2, ["t"]) + [{"id": "x", "interests": []},
                                               {"id": "y", "interests": []}]
    assert plan_file(data).row("t")["content_gain"] == 4      # 2 of 4 = 50%
    data["participants"].append({"id": "z", "interests": []})
    assert plan_file(data).row("t")["content_gain"] == 2      # 2 of 5 < 50%


# --- Steps 1 and 2: retained topics, R(t), P(t) ------------------------------------------

def test_only_known_and_interesting_topics_are_retained(plan_file):
    data = base_scenario()
    data["topics"] = ["known", "boring"]
    data["contents"] = (items("known", "A", 1) + items("boring", "A", 5)
                        + items("unknown", "A", 9))
    data["participants"] = people(2, ["known", "unknown"])
    run = plan_file(data)
    assert [r["topic"] for r in run.json["ranking"]] == ["known"]


def test_topic_with_everything_heard_is_dropped(plan_file):
    data = base_scenario()
    data["topics"] = ["heard", "fresh"]
    data["contents"] = items("heard", "A", 2, 1) + items("fresh", "B", 1)
    data["participants"] = people(2, ["heard", "fresh"],
                                  ["heard-i0", "heard-i1", "heard-d0"])
    run = plan_file(data)
    assert [r["topic"] for r in run.json["ranking"]] == ["fresh"]


def test_known_interesting_topic_without_content_is_dropped(plan_file):
    data = base_scenario()
    data["topics"] = ["empty"]
    data["participants"] = people(1, ["empty"])
    run = plan_file(data)
    assert run.json == {"robot": "cobot1", "selected": None, "ranking": []}


def test_item_stays_while_one_interested_participant_has_not_heard_it(plan_file):
    data = base_scenario()
    data["topics"] = ["t"]
    data["contents"] = items("t", "A", 2)
    data["participants"] = [
        {"id": "a", "interests": ["t"], "knowledge": ["t-i0", "t-i1"]},
        {"id": "b", "interests": ["t"], "knowledge": ["t-i0"]},
        {"id": "c", "interests": [], "knowledge": []},   # not interested: does not count
    ]
    row = plan_file(data).row("t")
    # R = {t-i1} (t-i0 heard by both interested); P = {b} (a heard all of R)
    assert (row["introduction"], row["details"], row["participants"]) == (1, 0, 1)
    assert row["content_gain"] == 1                      # 1 < 1.5: P x I


def test_distance_is_to_the_nearest_location_of_remaining_content(plan_file):
    data = base_scenario()
    data["topics"] = ["t"]
    data["contents"] = (items("t", "C", 1, prefix="near") + items("t", "B", 1, prefix="far")
                        + items("t", "A", 1, prefix="mid"))
    data["participants"] = people(1, ["t"], ["near-i0"])   # C's item is heard
    assert plan_file(data).row("t")["distance"] == 5.0


def test_nothing_left_gives_null_and_empty_ranking(plan_file):
    data = base_scenario()
    data["topics"] = ["t"]
    data["contents"] = items("t", "A", 2)
    data["participants"] = people(3, ["t"], ["t-i0", "t-i1"])
    run = plan_file(data)
    assert run.status == 0 and run.stderr == ""
    assert run.json == {"robot": "cobot1", "selected": None, "ranking": []}


def test_empty_group_gives_null(plan_file):
    data = base_scenario()
    data["topics"] = ["t"]
    data["contents"] = items("t", "A", 2)
    assert plan_file(data).json["selected"] is None


# --- Step 3: ranking order and the maximum -----------------------------------------------

def test_ranking_sorted_by_gain_and_largest_selected_even_if_covered(plan_file):
    data = two_topics(gain=(3, 2))
    data["topics"].append("tc")
    data["contents"] += items("tc", "C", 1)
    data["participants"][0]["interests"].append("tc")
    cover(data, ("cobot2", "ta"), ("cobot3", "ta"))
    run = plan_file(data)
    assert [(r["topic"], r["content_gain"]) for r in run.json["ranking"]] == [
        ("ta", 3), ("tb", 2), ("tc", 1)]
    assert run.json["selected"] == "ta"
    assert run.row("ta")["covered_by"] == ["cobot2", "cobot3"]


def test_ranking_ties_listed_in_name_order(plan_file):
    data = two_topics(where_a="B", where_b="A")
    data["topics"] = ["tb", "ta"]
    run = plan_file(data)
    assert [r["topic"] for r in run.json["ranking"]] == ["ta", "tb"]
    assert run.json["selected"] == "tb"                   # closer


# --- Steps 4-6: ties on the largest CG ----------------------------------------------------

def test_tie_not_covered_beats_covered_even_when_farther(plan_file):
    run = plan_file(cover(two_topics(where_a="C", where_b="B"), ("cobot2", "ta")))
    assert run.json["selected"] == "tb"


def test_tie_among_not_covered_closest_wins(plan_file):
    data = two_topics(where_a="B", where_b="A")
    data["topics"].append("tc")
    data["contents"] += items("tc", "C", 2)
    data["participants"][0]["interests"].append("tc")
    run = plan_file(cover(data, ("cobot2", "tc")))        # tc closest but covered
    assert run.json["selected"] == "tb"


def test_tie_all_covered_fewest_robots_wins_over_distance(plan_file):
    data = cover(two_topics(where_a="C", where_b="B"),
                 ("cobot2", "ta"), ("cobot3", "ta"), ("cobot4", "tb"))
    run = plan_file(data)
    assert run.json["selected"] == "tb"
    assert run.row("ta")["covered_by"] == ["cobot2", "cobot3"]
    assert run.row("tb")["covered_by"] == ["cobot4"]


def test_tie_all_covered_same_count_closest_wins(plan_file):
    data = cover(two_topics(where_a="B", where_b="A"), ("cobot2", "ta"), ("cobot3", "tb"))
    assert plan_file(data).json["selected"] == "tb"


@pytest.mark.parametrize("covered", [(), (("cobot2", "ta"), ("cobot3", "tb"))])
def test_remaining_tie_goes_to_first_name(plan_file, covered):
    data = cover(two_topics(where_a="A", where_b="D"), *covered)   # both 5 m away
    data["topics"] = ["tb", "ta"]
    run = plan_file(data)
    assert run.row("ta")["distance"] == run.row("tb")["distance"] == 5.0
    assert run.json["selected"] == "ta"


def test_other_robot_without_topic_covers_nothing(plan_file):
    data = two_topics(where_a="C", where_b="B")
    data["other_robots"] = [{"id": "cobot2", "topic": None, "location": "O"},
                            {"id": "cobot3", "topic": "elsewhere"}]
    run = plan_file(data)
    assert run.row("ta")["covered_by"] == [] and run.json["selected"] == "ta"


def test_other_robot_location_need_not_be_known(plan_file):
    """The spec's own example puts cobot2 on a location the file does not list."""
    data = two_topics()
    data["other_robots"] = [{"id": "cobot2", "topic": "ta", "location": "Office-3001"}]
    assert plan_file(data).status == 0


def test_distance_across_floors_uses_the_elevators(plan_file):
    data = base_scenario()
    data["floor_cost"] = 4.0
    data["locations"] += [{"id": "L1", "floor": 1, "x": 0.0, "y": 2.0, "kind": "elevator"},
                          {"id": "L3", "floor": 3, "x": 0.0, "y": 2.0, "kind": "elevator"},
                          {"id": "U", "floor": 3, "x": 0.0, "y": 5.0}]
    data["topics"] = ["t"]
    data["contents"] = items("t", "U", 1)
    data["participants"] = people(1, ["t"])
    assert plan_file(data).row("t")["distance"] == 2.0 + 2 * 4.0 + 3.0
