"""A visitor's profile fields, written once: what TourGuide.registerVisitor seals
(``mrtm.catalogue``), what the exchange codec carries and what the YAML of a group or a
demo day gives; ``mrtm.visitor_profile.check_field`` checks each by its kind."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ProfileField", "PROFILE", "PERSONAL", "REGISTERED"]


@dataclass(frozen=True)
class ProfileField:
    """One field of a visitor's profile: ``kind`` says how it is checked (``check_field``);
    ``registered``: the desk asks it and registerVisitor seals it (else the guide asks it
    on the tour)."""
    name: str
    kind: str               # text, years, topics or picture
    registered: bool = True


#: A visitor's profile, in its one order.
PROFILE = (ProfileField("name", "text"), ProfileField("age", "years"),
           ProfileField("origin", "text"), ProfileField("city", "text", registered=False),
           ProfileField("interests", "topics"), ProfileField("picture", "picture"))
#: What the visitor's consent covers: all but the interests.
PERSONAL = tuple(f.name for f in PROFILE if f.kind != "topics")
#: The fields TourGuide.registerVisitor carries (sealed).
REGISTERED = tuple(f.name for f in PROFILE if f.registered)
