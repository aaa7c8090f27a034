"""Value objects for locations, topics, content, robots, participants and tours."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from mrtm.core.languages import DEFAULT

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
    #: (language, tourInformation text) sorted by language: what the robot says, in each
    #: language it can be told in (an untagged text is English; a str is the English text)
    texts: tuple[tuple[str, str], ...] = (("en", ""),)
    details: tuple[str, ...] = ()   # ids of the details items of an introduction

    def __post_init__(self):
        if self.level not in LEVELS:
            raise ValueError(f"content {self.id!r}: level {self.level!r} is not one of {LEVELS}")
        texts = {"en": self.texts} if isinstance(self.texts, str) else dict(self.texts)
        object.__setattr__(self, "texts", tuple(sorted(texts.items())))

    @property
    def languages(self) -> frozenset[str]:
        """The languages it can be told in."""
        return frozenset(lang for lang, _ in self.texts)

    def text(self, language: str) -> str | None:
        """What the robot says in ``language`` (None: not told in it)."""
        return dict(self.texts).get(language)

    @property
    def information(self) -> str:
        """Its English text ("" when it has none)."""
        return self.text("en") or ""


@dataclass
class Participant:
    """A visitor in a guide's group, with interests and the content ids already heard."""
    id: str
    interests: frozenset[str] = frozenset()
    knowledge: frozenset[str] = frozenset()
    profile: dict[str, str] = field(default_factory=dict)   # name, age, picture, origin, city

    @property
    def language(self) -> str:
        """The language they are toured in (their profile's, else the default)."""
        return self.profile.get("language") or DEFAULT[0]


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
