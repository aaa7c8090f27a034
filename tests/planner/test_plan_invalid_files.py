"""Invalid scenario files: exit status 2 and one stderr line naming the problem."""
from __future__ import annotations

import copy

import pytest

from mrtm.planner import ScenarioError, parse_scenario
from planner_helpers import base_scenario, items, run_plan


def valid() -> dict:
    data = base_scenario()
    data["topics"] = ["t"]
    data["contents"] = items("t", "A", 1, 1)
    data["participants"] = [{"id": "anna", "interests": ["t"], "knowledge": ["t-i0"]}]
    data["other_robots"] = [{"id": "cobot2", "topic": "t", "location": "B"}]
    return data


def edit(path: str, value=None, delete: bool = False):
    """A change to valid(): set (or delete) the field at a dotted path (list indexes ok)."""
    def change(data):
        *parents, last = path.split(".")
        node = data
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        last = int(last) if isinstance(node, list) else last
        if delete:
            del node[last]
        else:
            node[last] = value
        return data
    return change


CASES = {
    "unknown knowledge id": (edit("participants.0.knowledge", ["t-i0", "c99"]),
                             ["participant 'anna'", "unknown content id 'c99'", "knowledge"]),
    "content on unknown location": (edit("contents.1.location", "Nowhere"),
                                    ["content 't-d0'", "unknown location 'Nowhere'"]),
    "missing robot": (edit("robot", delete=True), ["missing field 'robot'"]),
    "missing location": (edit("location", delete=True), ["missing field 'location'"]),
    "missing topics": (edit("topics", delete=True), ["missing field 'topics'"]),
    "missing participants": (edit("participants", delete=True),
                             ["missing field 'participants'"]),
    "missing contents": (edit("contents", delete=True), ["missing field 'contents'"]),
    "missing locations": (edit("locations", delete=True), ["missing field 'locations'"]),
    "missing content level": (edit("contents.0.level", delete=True),
                              ["content 't-i0'", "missing field 'level'"]),
    "missing content topic": (edit("contents.0.topic", delete=True),
                              ["content 't-i0'", "missing field 'topic'"]),
    "missing participant id": (edit("participants.0.id", delete=True),
                               ["participants[0]", "missing field 'id'"]),
    "missing floor": (edit("locations.1.floor", delete=True),
                      ["locations[1]", "missing field 'floor'"]),
    "missing other robot id": (edit("other_robots.0.id", delete=True),
                               ["other_robots[0]", "missing field 'id'"]),
    "x not a number": (edit("locations.1.x", "far"),
                       ["locations[1]", "'x' must be a number", "a string"]),
    "floor not an integer": (edit("locations.1.floor", 1.5),
                             ["locations[1]", "'floor' must be an integer"]),
    "topics not a list": (edit("topics", "t"), ["'topics' must be a list"]),
    "knowledge not a list": (edit("participants.0.knowledge", "t-i0"),
                             ["participant 'anna'", "'knowledge' must be a list"]),
    "id not a string": (edit("contents.0.id", 7), ["contents[0]", "'id' must be a non-empty"]),
    "threshold not a number": (edit("detail_threshold", "half"),
                               ["'detail_threshold' must be a number"]),
    "threshold above 1": (edit("detail_threshold", 1.5),
                          ["detail_threshold must be between 0 and 1"]),
    "negative floor cost": (edit("floor_cost", -1), ["floor_cost must not be negative"]),
    "unknown level": (edit("contents.0.level", "summary"),
                      ["content 't-i0'", "level 'summary'"]),
    "unknown field": (edit("detail_treshold", 0.5), ["unknown field 'detail_treshold'"]),
    "participant not a mapping": (edit("participants.0", "anna"),
                                  ["participants[0]", "must be a mapping"]),
    "duplicate content id": (edit("contents.1.id", "t-i0"),
                             ["contents", "duplicate id 't-i0'"]),
    "duplicate location id": (edit("locations.1.id", "O"), ["locations", "duplicate id 'O'"]),
    "robot location unknown": (edit("location", "Mars"), ["robot location 'Mars'"]),
    "robot among other robots": (edit("other_robots.0.id", "cobot1"),
                                 ["other_robots", "'cobot1' is the planning robot"]),
    "information not a string": (edit("contents.0.information", ["hello"]),
                                 ["content 't-i0'", "'information' must be a string"]),
    "knowledge item not a string": (edit("participants.0.knowledge", [3]),
                                    ["participant 'anna'", "list of non-empty strings"]),
    "unknown participant field": (edit("participants.0.intrests", ["t"]),
                                  ["participants[0]", "unknown field 'intrests'"]),
    "unknown details id": (edit("contents.0.details", ["t-d7"]),
                           ["content 't-i0'", "unknown content id 't-d7'", "details"]),
}


def check_invalid(run, words):
    assert run.status == 2, (run.stdout, run.stderr)
    assert run.stdout == ""
    lines = run.stderr.splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith("mrtm-plan: error: ")
    for word in words:
        assert word in lines[0], lines[0]


@pytest.mark.parametrize("name", sorted(CASES))
def test_invalid_file_exits_2_naming_the_problem(plan_file, name):
    change, words = CASES[name]
    check_invalid(plan_file(change(valid())), words)


def test_the_valid_base_is_valid(plan_file):
    assert plan_file(valid()).status == 0


@pytest.mark.parametrize("name", sorted(CASES))
def test_parse_scenario_raises_one_error_class(name):
    change, words = CASES[name]
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(change(copy.deepcopy(valid())))
    assert all(word in str(caught.value) for word in words)


@pytest.mark.parametrize("text,words", [
    ("robot: [unclosed\n  - x: {\n", ["not valid YAML"]),
    ("", ["the file is empty"]),
    ("- just\n- a list\n", ["must be a mapping, got a list"]),
])
def test_unreadable_documents(plan_file, text, words):
    check_invalid(plan_file(text), words)


def test_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    check_invalid(run_plan(path), [str(path), "cannot read"])


def test_error_names_the_file(plan_file):
    run = plan_file(edit("robot", delete=True)(valid()))
    assert "scenario-0.yaml: missing field 'robot'" in run.stderr
