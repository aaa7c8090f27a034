"""A visitor's profile fields, written once: what TourGuide.registerVisitor seals
(``mrtm.catalogue``), what the exchange codec carries and what the YAML of a group or a
demo day gives; ``mrtm.visitor_profile.check_field`` checks each by its kind."""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ProfileField", "PROFILE", "PERSONAL", "ALWAYS", "REGISTERED"]


@dataclass(frozen=True)
class ProfileField:
    """One field of a visitor's profile: ``kind`` says how it is checked (``check_field``);
    ``registered``: the desk asks it and registerVisitor seals it (else the guide asks it
    on the tour)."""
    name: str
    kind: str               # text, years, topics, picture or language
    registered: bool = True


#: A visitor's profile, in its one order.
PROFILE = (ProfileField("name", "text"), ProfileField("age", "years"),
           ProfileField("origin", "text"), ProfileField("city", "text", registered=False),
           ProfileField("interests", "topics"), ProfileField("picture", "picture"),
           ProfileField("language", "language"))
#: What the visitor's consent covers: all but the interests and the language they are toured
#: in (kept, and handed on, without it: a guide needs both to tour them).
PERSONAL = tuple(f.name for f in PROFILE if f.kind not in ("topics", "language"))
#: What a guide is handed of a visitor who keeps the rest to themselves.
ALWAYS = tuple(f.name for f in PROFILE if f.name not in PERSONAL)
#: The fields TourGuide.registerVisitor carries (sealed).
REGISTERED = tuple(f.name for f in PROFILE if f.registered)
