"""What a tour guide shows the others and the interface, and what an operator may ask
of it: plain values (the LCM edge encodes them, ``mrtm.teambus.collab_codec``)."""
from __future__ import annotations

import dataclasses

__all__ = ["Member", "GuideStatus", "GuideCommand", "COMMANDS", "PrivacyRequest",
           "PRIVACY_KINDS"]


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

    @property
    def members(self) -> tuple[str, ...]:
        return tuple(m.id for m in self.group)


@dataclasses.dataclass(frozen=True)
class GuideCommand:
    """An operator's change to a running guide: admit, remove or set_topics."""
    robot: str
    command: str
    participant: Member | None = None
    topics: tuple[str, ...] = ()
    id: str = ""


COMMANDS = ("admit", "remove", "set_topics")


@dataclasses.dataclass(frozen=True)
class PrivacyRequest:
    """On MRTM_PRIVACY: ``forget`` (erase ``visitor`` now) or ``who`` (whom do you hold?),
    and the answers ``forgot`` (``held``: there was data) and ``holds`` (``visitors``)."""
    kind: str
    id: str
    robot: str
    visitor: str = ""
    held: bool = False
    visitors: tuple[str, ...] = ()


PRIVACY_KINDS = ("forget", "forgot", "who", "holds")
