"""The worked example of paper §5.4, through the installed mrtm-plan console script."""
from __future__ import annotations

import math
import subprocess
import sys

from mrtm.planner import load_scenario
from planner_helpers import PAPER_EXAMPLE, run_plan


def test_paper_example_ranking_and_selection():
    run = run_plan(PAPER_EXAMPLE)
    assert run.status == 0, run.stderr
    assert run.stderr == ""
    assert run.json == {
        "robot": "cobot1",
        "selected": "people",
        "ranking": [
            {"topic": "architecture", "content_gain": 18, "participants": 3,
             "introduction": 4, "details": 2, "covered_by": ["cobot2"], "distance": 21.5},
            {"topic": "people", "content_gain": 18, "participants": 3,
             "introduction": 3, "details": 3, "covered_by": [], "distance": 10.0},
            {"topic": "research", "content_gain": 8, "participants": 2,
             "introduction": 4, "details": 3, "covered_by": [],
             "distance": math.hypot(12.0, 4.0)},
        ],
    }


def test_paper_example_step_counts():
    """Step 1 retains research 9, architecture 7, people 11, history 10 items."""
    scenario = load_scenario(PAPER_EXAMPLE)
    group = scenario.participants
    retained = {t for t in scenario.robot.topics if any(t in p.interests for p in group)}
    assert retained == {"research", "architecture", "people", "history"}
    counts = {t: sum(1 for c in scenario.contents if c.topic == t) for t in retained}
    assert counts == {"research": 9, "architecture": 7, "people": 11, "history": 10}
    assert len(group) == 5
    selection = scenario.select()
    assert selection.score("history") is None      # everything heard: dropped
    assert selection.score("art") is None          # nobody interested
    assert selection.score("food") is None         # cobot1 does not know it


def test_paper_example_pretty_output_is_the_same_json():
    assert run_plan(PAPER_EXAMPLE, "--indent", "2").json == run_plan(PAPER_EXAMPLE).json


def test_paper_example_delivery_of_people():
    """people is not shared: nearest first, details everywhere (3 of 5 >= 50%)."""
    stops = load_scenario(PAPER_EXAMPLE).deliver("people")
    assert [(s.location, s.contents) for s in stops] == [
        ("Office-7105", ("p1", "p7")), ("Office-7110", ("p2", "p8")),
        ("Office-4010", ("p3", "p9"))]
    assert all(s.with_details for s in stops)


def test_paper_example_delivery_of_architecture_starts_far_from_cobot2():
    """architecture is shared with cobot2 on floor 3: start at the farthest stop."""
    stops = load_scenario(PAPER_EXAMPLE).deliver("architecture")
    assert [s.location for s in stops] == ["Office-7240", "Office-7230", "Office-7215",
                                           "Office-4015"]
    assert stops[0].contents == ("a4",)            # a7 heard by everyone interested


def test_paper_example_research_without_details():
    """research: P=2 of 5 is below 50%, so only introductions are told (CG = P x I)."""
    stops = load_scenario(PAPER_EXAMPLE).deliver("research")
    assert [s.contents for s in stops] == [("r1",), ("r2",), ("r3",), ("r4",)]
    assert not any(s.with_details for s in stops)


def test_planner_imports_neither_ros_nor_lcm():
    code = ("import sys, mrtm.planner, mrtm.planner.cli; "
            "print(sorted(m for m in ('rospy', 'lcm') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
