"""Scenario files for ``mrtm-plan``: YAML read and checked into semantic concepts.

The format is the one of ``docs/scenario.md``. Beyond it, a location may carry a
``kind`` (``elevator`` areas are used for distances across floors), a content item an
``information`` text and ``details`` ids, a participant a ``profile``, and the file a
``floor_cost``. Any other field, and every inconsistency, raises :class:`ScenarioError`
with one line naming the problem. Other robots' locations are not checked: the spec's
own example puts ``cobot2`` on a location the file does not list.
"""
from __future__ import annotations

import logging
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import yaml

from mrtm.core.languages import SPOKEN
from mrtm.semantic.concepts import LEVELS, Content, Location, Participant, Robot
from mrtm.planner.delivery import Stop, plan_delivery
from mrtm.planner.errors import ScenarioError
from mrtm.planner.floorplan import FLOOR_COST, Floorplan
from mrtm.planner.selection import DETAIL_THRESHOLD, Coverage, Selection, select_topic

log = logging.getLogger(__name__)

_MISSING = object()


@dataclass(frozen=True, eq=False)
class Scenario:
    """One robot, its group, the content and the building, as the planner sees them."""
    robot: Robot
    participants: tuple[Participant, ...]
    contents: tuple[Content, ...]
    floorplan: Floorplan
    others: tuple[Coverage, ...] = ()
    detail_threshold: float = DETAIL_THRESHOLD

    def select(self) -> Selection:
        """Topic selection (Fig. 7) for this scenario's robot."""
        return select_topic(self.robot, self.participants, self.contents, self.floorplan,
                            self.others, detail_threshold=self.detail_threshold)

    def deliver(self, topic: str) -> tuple[Stop, ...]:
        """The visit plan of ``topic`` for this scenario's robot and group."""
        return plan_delivery(self.robot, topic, self.participants, self.contents,
                             self.floorplan, self.others,
                             detail_threshold=self.detail_threshold)


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _at(where: str, problem: str) -> ScenarioError:
    return ScenarioError(f"{where}: {problem}" if where else problem)


class _Fields:
    """Reads the fields of one YAML mapping; errors name ``where`` and the field."""

    def __init__(self, where: str, data: object, allowed: tuple[str, ...]):
        if not isinstance(data, Mapping):
            raise _at(where, f"must be a mapping, got {_kind(data)}")
        for key in data:
            if key not in allowed:
                raise _at(where, f"unknown field {key!r}")
        self.where, self.data = where, data

    def _get(self, key, default):
        value = self.data.get(key, _MISSING)
        if value is _MISSING or (value is None and default is not _MISSING):
            if default is _MISSING:
                raise _at(self.where, f"missing field {key!r}")
            return default
        return value

    def wrong(self, key, wanted, value):
        return _at(self.where, f"field {key!r} must be {wanted}, got {_kind(value)}")

    def text(self, key, default=_MISSING, optional=False) -> str | None:
        value = self._get(key, None if optional else default)
        if value is None and optional:
            return None
        if not isinstance(value, str) or not value:
            raise self.wrong(key, "a non-empty string", value)
        return value

    def number(self, key, default=_MISSING) -> float:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.wrong(key, "a number", value)
        return float(value)

    def integer(self, key) -> int:
        value = self._get(key, _MISSING)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.wrong(key, "an integer", value)
        return value

    def texts(self, key, default=_MISSING) -> list[str]:
        value = self._get(key, default)
        if not isinstance(value, list):
            raise self.wrong(key, "a list", value)
        for item in value:
            if not isinstance(item, str) or not item:
                raise self.wrong(key, "a list of non-empty strings", item)
        return list(value)

    def items(self, key, default=_MISSING) -> list:
        value = self._get(key, default)
        if not isinstance(value, list):
            raise self.wrong(key, "a list", value)
        return value

    def mapping(self, key) -> dict[str, str]:
        value = self._get(key, {})
        if not isinstance(value, Mapping) or not all(
                isinstance(k, str) and isinstance(v, (str, int, float)) for k, v in value.items()):
            raise self.wrong(key, "a mapping of names to values", value)
        return {k: str(v) for k, v in value.items()}


def _kind(value: object) -> str:
    if value is None:
        return "nothing"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a mapping"}.get(type(value), type(value).__name__)


def _unique(section: str, things: list, key: Callable) -> dict:
    table = {}
    for thing in things:
        ident = key(thing)
        if ident in table:
            raise ScenarioError(f"{section}: duplicate id {ident!r}")
        table[ident] = thing
    return table


def _location(i: int, raw) -> Location:
    f = _Fields(f"locations[{i}]", raw, ("id", "floor", "x", "y", "kind"))
    return Location(f.text("id"), f.integer("floor"), f.number("x"), f.number("y"),
                    f.text("kind", "office"))


def _content(i: int, raw, locations: Mapping[str, Location]) -> Content:
    f = _Fields(f"contents[{i}]", raw,
                ("id", "topic", "level", "location", "information", "details"))
    ident = f.text("id")
    f.where = f"content {ident!r}"
    level = f.text("level")
    if level not in LEVELS:
        raise ScenarioError(f"{f.where}: level {level!r} is not one of {', '.join(LEVELS)}")
    where = f.text("location")
    if where not in locations:
        raise ScenarioError(f"{f.where}: unknown location {where!r}")
    information = f.data.get("information", "")
    if isinstance(information, str):
        texts = {"en": information}
    elif isinstance(information, dict) and information and all(
            lang in SPOKEN and isinstance(t, str) for lang, t in information.items()):
        texts = information
    else:
        raise f.wrong("information", "a string (English) or a mapping of language code "
                      f"({', '.join(SPOKEN)}) to text", information)
    return Content(ident, f.text("topic"), level, where, texts=tuple(texts.items()),
                   details=tuple(f.texts("details", [])))


def _participant(i: int, raw, contents: Mapping[str, Content]) -> Participant:
    f = _Fields(f"participants[{i}]", raw, ("id", "interests", "knowledge", "profile"))
    ident = f.text("id")
    f.where = f"participant {ident!r}"
    knowledge = f.texts("knowledge", [])
    for content_id in knowledge:
        if content_id not in contents:
            raise ScenarioError(f"{f.where}: unknown content id {content_id!r} in knowledge")
    return Participant(ident, frozenset(f.texts("interests", [])), frozenset(knowledge),
                       f.mapping("profile"))


def _other(i: int, raw) -> Coverage:
    f = _Fields(f"other_robots[{i}]", raw, ("id", "topic", "location"))
    return Coverage(f.text("id"), f.text("topic", optional=True),
                    f.text("location", optional=True))


_TOP = ("robot", "location", "topics", "detail_threshold", "floor_cost", "participants",
        "contents", "locations", "other_robots")


def parse_scenario(data: object, source: str = "") -> Scenario:
    """Check a loaded YAML document and build the Scenario; ScenarioError on a problem.

    ``source`` (a file name) prefixes every error message when given.
    """
    try:
        return _parse(data)
    except ScenarioError as exc:
        if not source:
            raise
        raise _at(source, str(exc)) from exc


def _parse(data: object) -> Scenario:
    top = _Fields("", data, _TOP)
    robot_id = top.text("robot")
    here = top.text("location")
    topics = top.texts("topics")
    threshold = top.number("detail_threshold", DETAIL_THRESHOLD)
    if not 0 <= threshold <= 1:
        raise ScenarioError(f"detail_threshold must be between 0 and 1, got {threshold!r}")
    floor_cost = top.number("floor_cost", FLOOR_COST)
    if floor_cost < 0:
        raise ScenarioError(f"floor_cost must not be negative, got {floor_cost!r}")
    locations = _unique("locations", [_location(i, raw) for i, raw in
                                      enumerate(top.items("locations"))], lambda x: x.id)
    if here not in locations:
        raise ScenarioError(f"robot location {here!r} is not among the locations")
    contents = _unique("contents", [_content(i, raw, locations) for i, raw in
                                    enumerate(top.items("contents"))], lambda x: x.id)
    for item in contents.values():
        for ref in item.details:
            if ref not in contents:
                raise ScenarioError(f"content {item.id!r}: unknown content id {ref!r} "
                                    f"in details")
    group = _unique("participants", [_participant(i, raw, contents) for i, raw in
                                     enumerate(top.items("participants"))], lambda x: x.id)
    others = _unique("other_robots", [_other(i, raw) for i, raw in
                                      enumerate(top.items("other_robots", []))],
                     lambda x: x.robot)
    if robot_id in others:
        raise ScenarioError(f"other_robots: {robot_id!r} is the planning robot itself")
    robot = Robot(robot_id, topics=frozenset(topics), location=here,
                  participants=tuple(group))
    return Scenario(robot, tuple(group.values()), tuple(contents.values()),
                    Floorplan(locations, floor_cost),
                    tuple(others.values()), threshold)


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read and check a scenario YAML file; ScenarioError names the file and the problem."""
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
    except OSError as exc:
        raise _at(name, f"cannot read: {exc.strerror or exc}") from exc
    except yaml.YAMLError as exc:
        raise _at(name, f"not valid YAML: {_one_line(exc)}") from exc
    if data is None:
        raise _at(name, "the file is empty")
    log.debug("loaded scenario %s", name)
    return parse_scenario(data, source=name)
