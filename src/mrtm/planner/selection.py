"""Topic selection of the Tour Planner: Fig. 7 with ContentGain, Eq. (1) (paper §5.4).

The meaning of every step, the tie rules and the JSON form are fixed by
``docs/scenario.md``; ``mrtm-plan`` and the tour guide node both call
:func:`select_topic`.
"""
from __future__ import annotations

import functools
import logging
from collections.abc import Iterable
from dataclasses import dataclass
from fractions import Fraction

from mrtm.semantic.concepts import DETAILS, INTRODUCTION, Content, Participant, Robot
from mrtm.planner.errors import PlannerError
from mrtm.planner.floorplan import FLOOR_COST, Places, as_floorplan, require

log = logging.getLogger(__name__)

DETAIL_THRESHOLD = 0.5
"""Default share of the group that must be interested for details to count (Eq. 1)."""


@dataclass(frozen=True)
class Coverage:
    """What another guide covers right now: its topic (None: none) and where it stands."""
    robot: str
    topic: str | None
    location: str | None = None

    @classmethod
    def of(cls, robot: Robot) -> "Coverage":
        """The coverage of a Robot concept: its current topic and location."""
        return cls(robot.id, robot.current_topic, robot.location)


@dataclass(frozen=True)
class TopicScore:
    """One row of the ranking: the counts of Eq. (1) for a topic and its tie-break data."""
    topic: str
    content_gain: int
    participants: int
    introduction: int
    details: int
    covered_by: tuple[str, ...]
    distance: float
    remaining: tuple[str, ...] = ()     # ids of R(t), sorted
    interested: tuple[str, ...] = ()    # ids of the participants counted in P(t), sorted

    def to_dict(self) -> dict:
        """The ranking entry of the spec's JSON."""
        return {"topic": self.topic, "content_gain": self.content_gain,
                "participants": self.participants, "introduction": self.introduction,
                "details": self.details, "covered_by": list(self.covered_by),
                "distance": self.distance}


@dataclass(frozen=True)
class Selection:
    """The planner's answer for one robot: the selected topic (or None) and the ranking."""
    robot: str
    selected: str | None
    ranking: tuple[TopicScore, ...]

    def score(self, topic: str) -> TopicScore | None:
        """The ranking entry of a topic, None when the topic was not retained."""
        return next((row for row in self.ranking if row.topic == topic), None)

    def to_dict(self) -> dict:
        """The spec's JSON object: robot, selected, ranking."""
        return {"robot": self.robot, "selected": self.selected,
                "ranking": [row.to_dict() for row in self.ranking]}


@functools.lru_cache(maxsize=64)
def exact_share(threshold: float) -> Fraction:
    """The threshold as the decimal fraction it was written as (0.7 -> 7/10)."""
    value = Fraction(repr(float(threshold)))
    if not 0 <= value <= 1:
        raise PlannerError(f"detail_threshold must be between 0 and 1, got {threshold!r}")
    return value


def content_gain(participants: int, introduction: int, details: int, group_size: int,
                 detail_threshold: float = DETAIL_THRESHOLD) -> int:
    """Eq. (1): P·(I+D) when P >= threshold x group size, else P·I."""
    if participants >= exact_share(detail_threshold) * group_size:
        return participants * (introduction + details)
    return participants * introduction


def coverage_by_topic(robot_id: str, others: Iterable[Coverage]) -> dict[str, tuple[str, ...]]:
    """Topic -> sorted ids of the other robots covering it (the robot itself is ignored)."""
    table: dict[str, set[str]] = {}
    for other in others:
        if other.topic is None or other.robot == robot_id:
            continue
        table.setdefault(other.topic, set()).add(other.robot)
    return {topic: tuple(sorted(ids)) for topic, ids in table.items()}


def remaining_content(topic: str, participants: Iterable[Participant],
                      contents: Iterable[Content]) -> list[Content]:
    """R(t): items of t not yet heard by at least one participant interested in t."""
    interested = [p for p in participants if topic in p.interests]
    return [c for c in contents if c.topic == topic
            and any(c.id not in p.knowledge for p in interested)]


def score_topics(robot: Robot, participants: Iterable[Participant],
                 contents: Iterable[Content],
                 locations: Places,
                 others: Iterable[Coverage] = (), *,
                 detail_threshold: float = DETAIL_THRESHOLD,
                 floor_cost: float = FLOOR_COST) -> list[TopicScore]:
    """The retained topics with their counts, sorted by content_gain then topic name."""
    group = list(participants)
    exact_share(detail_threshold)   # checks the range before any work
    plan = as_floorplan(locations, floor_cost)
    if robot.location is None:
        raise PlannerError(f"robot {robot.id!r} has no location")
    origin = require(plan, robot.location)
    covered = coverage_by_topic(robot.id, others)
    items = [c for c in contents if c.topic in robot.topics]
    rows = []
    for topic in sorted(robot.topics):
        interested = [p for p in group if topic in p.interests]
        if not interested:
            continue
        left = sorted(remaining_content(topic, interested, items), key=lambda c: c.id)
        if not left:
            log.debug("topic %s dropped: everything heard", topic)
            continue
        hearers = sorted(p.id for p in interested
                         if any(c.id not in p.knowledge for c in left))
        n_intro = sum(1 for c in left if c.level == INTRODUCTION)
        n_details = sum(1 for c in left if c.level == DETAILS)
        count = len(hearers)
        gain = content_gain(count, n_intro, n_details, len(group), detail_threshold)
        where = {require(plan, c.location) for c in left}
        distance = min(plan.distance(origin, loc) for loc in where)
        rows.append(TopicScore(topic, gain, count, n_intro, n_details,
                               covered.get(topic, ()), distance,
                               tuple(c.id for c in left), tuple(hearers)))
    rows.sort(key=lambda row: (-row.content_gain, row.topic))
    return rows


def tie_break_key(row: TopicScore) -> tuple:
    """Among topics tied on CG: not covered first, then fewest robots, closest, name."""
    return (len(row.covered_by), row.distance, row.topic)


def select_topic(robot: Robot, participants: Iterable[Participant],
                 contents: Iterable[Content],
                 locations: Places,
                 others: Iterable[Coverage] = (), *,
                 detail_threshold: float = DETAIL_THRESHOLD,
                 floor_cost: float = FLOOR_COST) -> Selection:
    """Fig. 7 for one robot and its group; ``selected`` is None when nothing is left."""
    rows = score_topics(robot, participants, contents, locations, others,
                        detail_threshold=detail_threshold, floor_cost=floor_cost)
    if not rows:
        return Selection(robot.id, None, ())
    best = rows[0].content_gain
    chosen = min((row for row in rows if row.content_gain == best), key=tie_break_key)
    log.info("robot %s selects %s (CG %d)", robot.id, chosen.topic, best)
    return Selection(robot.id, chosen.topic, tuple(rows))
