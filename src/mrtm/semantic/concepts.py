"""Value objects for locations, topics, content, robots, participants and tours."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

INTRODUCTION = "introduction"
DETAILS = "details"
LEVELS = (INTRODUCTION, DETAILS)


@dataclass(frozen=True)
class Location:
    """A place in the building: an office, an elevator area, a floor, the building."""
    id: str
    floor: int
    x: float = 0.0
    y: float = 0.0
    kind: str = "office"     # office | elevator | floor | building

    def distance(self, other: "Location") -> float:
        """Euclidean distance of (x, y) on the floor plan; floors are not compared."""
        return math.hypot(self.x - other.x, self.y - other.y)


@dataclass(frozen=True)
class Topic:
    """A subject of content (architecture, history, research, people ...)."""
    name: str


@dataclass(frozen=True)
class Content:
    """One item a guide can tell: a topic at a location, at one level of detail."""
    id: str
    topic: str
    level: str               # INTRODUCTION | DETAILS
    location: str            # Location.id
    information: str = ""    # tourInformation text, what the robot says
    details: tuple[str, ...] = ()   # ids of the details items of an introduction

    def __post_init__(self):
        if self.level not in LEVELS:
            raise ValueError(f"content {self.id!r}: level {self.level!r} is not one of {LEVELS}")


@dataclass
class Participant:
    """A visitor in a guide's group, with interests and the content ids already heard."""
    id: str
    interests: frozenset[str] = frozenset()
    knowledge: frozenset[str] = frozenset()
    profile: dict[str, str] = field(default_factory=dict)   # name, age, picture, origin, city


@dataclass
class Robot:
    """A mobile robot: a receptionist or a companion (tour guide)."""
    id: str
    kind: str = "companion"  # companion | receptionist
    topics: frozenset[str] = frozenset()       # topics the robot knows / is interested in
    location: str | None = None
    participants: tuple[str, ...] = ()         # Participant ids of its group
    current_topic: str | None = None


@dataclass(frozen=True)
class GuidedTour:
    """One content item given by a guide to its participants at a time."""
    id: str
    content: str             # Content.id
    guide: str               # Robot.id
    participants: tuple[str, ...]
    timestamp: str           # ISO 8601
