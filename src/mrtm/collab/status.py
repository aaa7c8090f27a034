"""What a tour guide shows the others and the interface, and what an operator may ask
of it: plain values (the LCM edge encodes them, ``mrtm.wire.collab_codec``)."""
from __future__ import annotations

import dataclasses

__all__ = ["Member", "GuideStatus", "GuideCommand", "COMMANDS", "PrivacyRequest",
           "PRIVACY_KINDS", "MAX_ERASED", "TourRecord", "Picture", "RecordWant"]


@dataclasses.dataclass(frozen=True)
class Member:
    """A participant as the guide interface shows them."""
    id: str
    name: str = ""
    age: str = ""
    origin: str = ""
    city: str = ""
    interests: tuple[str, ...] = ()
    coverage: float = 0.0
    #: False: the visitor lets the guides keep no profile (only the interests given)
    consent: bool = True
    #: the key of their picture (``Picture``), "" for none
    picture: str = ""
    #: the language they are toured in (mrtm.core.languages), "" for the default
    language: str = ""


@dataclasses.dataclass(frozen=True)
class GuideStatus:
    """What a guide announces while touring."""
    robot: str
    utime: int = 0
    topic: str = ""
    location: str = ""
    next_location: str = ""
    floor: int = 0
    group: tuple[Member, ...] = ()
    told: int = 0
    topics: tuple[str, ...] = ()
    transfers_in: int = 0
    #: the tour task the robot holds (booked or under way), "" for none: what
    #: TourGuide.registerVisitor takes to add a visitor to this guide's group
    tour: str = ""
    #: admitted, not shown in the group until confirmed (known to every live guide)
    joining: tuple[str, ...] = ()

    @property
    def members(self) -> tuple[str, ...]:
        return tuple(m.id for m in self.group)


@dataclasses.dataclass(frozen=True)
class GuideCommand:
    """An operator's change to a running guide: remove or set_topics (a visitor joins by
    TourGuide.registerVisitor)."""
    robot: str
    command: str
    participant: Member | None = None
    topics: tuple[str, ...] = ()
    id: str = ""


COMMANDS = ("remove", "set_topics")


@dataclasses.dataclass(frozen=True)
class PrivacyRequest:
    """On MRTM_PRIVACY: ``forget`` (erase ``visitor`` now) or ``who`` (whom do you hold?),
    and the answers ``forgot`` (``held``: there was data) and ``holds`` (``visitors``);
    ``erased``: a guide tells the others whom it erased (``visitors``), that they do too."""
    kind: str
    id: str
    robot: str
    visitor: str = ""
    held: bool = False
    visitors: tuple[str, ...] = ()


PRIVACY_KINDS = ("forget", "forgot", "who", "holds", "erased")
#: The most visitors one ``erased`` message names.
MAX_ERASED = 1000


@dataclasses.dataclass(frozen=True)
class TourRecord:
    """One item a guide told (its ``seq``-th), when, where, on which topic, to whom."""
    robot: str
    seq: int
    utime: int
    place: str
    topic: str
    content: str
    members: tuple[str, ...] = ()


@dataclasses.dataclass(frozen=True)
class Picture:
    """A visitor's picture (a data: URI, ``mrtm.visitor_profile``), by its key, from ``robot``."""
    robot: str
    key: str
    data: str


@dataclasses.dataclass(frozen=True)
class RecordWant:
    """``robot`` asks guide ``asked`` for the tour records after ``since``, and any holder
    for the ``pictures`` (keys) it lacks."""
    robot: str
    asked: str = ""
    since: int = 0
    pictures: tuple[str, ...] = ()
