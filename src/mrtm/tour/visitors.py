"""A visitor handed to a guide (TourGuide.registerVisitor), and the pictures it holds.

* ``registration(args)``: the method's arguments, opened, as a Participant and their
  picture; BadArguments naming the field. Without consent only the interests and the
  language are kept: nothing else of theirs is looked at.
* ``PictureStore``: the pictures of the visitors whose profile this guide holds, by key (a
  random token, never derived from the picture or the visitor). The knowledge base names
  a picture ``urn:mrtm:picture:<key>`` in the visitor's profile, so an exchange carries the
  key, not the image; a picture goes with the profile that names it (retention, erasure,
  ``mrtm.tour.privacy``).
"""
from __future__ import annotations

import secrets
from typing import Mapping

from mrtm.core.ids import ID
from mrtm.core.errors import BadArguments
from mrtm.visitor_profile import ALWAYS, REGISTERED, check_field
from mrtm.semantic.concepts import Participant

__all__ = ["registration", "PictureStore", "PICTURE_URN", "picture_key"]

PICTURE_URN = "urn:mrtm:picture:"


def picture_key(uri: str) -> str:
    """The key of a profile's picture (``""`` for none)."""
    return uri[len(PICTURE_URN):] if uri.startswith(PICTURE_URN) else ""


def registration(args: Mapping) -> tuple[Participant, str]:
    """``(participant, picture)`` from TourGuide.registerVisitor's opened arguments;
    the picture is a data: URI or ``""``; BadArguments names the field that is wrong."""
    visitor = str(args.get("visitor", ""))
    if not ID.fullmatch(visitor):
        raise BadArguments("TourGuide.registerVisitor: visitor must be a pseudonymous id "
                           "(letters, digits, _ and -, at most 64)")
    # without consent nothing but the interests and the language is looked at
    names = REGISTERED if args.get("consent") else ALWAYS
    try:
        given = {name: check_field(name, args.get(name, "")) for name in names}
    except BadArguments as exc:
        raise BadArguments(f"TourGuide.registerVisitor: {exc}") from None
    interests = frozenset(given.pop("interests"))
    if not args.get("consent"):
        kept = {k: v for k, v in given.items() if v}
        return Participant(visitor, interests, profile={**kept, "consent": "false"}), ""
    picture = given.pop("picture")
    return Participant(visitor, interests, profile={k: v for k, v in given.items() if v}), \
        picture


class PictureStore:
    """Pictures by key, each with the visitor it shows."""

    def __init__(self):
        self._pictures: dict[str, tuple[str, str]] = {}     # key -> (visitor, data: URI)

    def add(self, visitor: str, picture: str, key: str | None = None) -> str:
        """Keep ``picture`` of ``visitor`` (a new key unless given); its key."""
        key = key or secrets.token_hex(8)
        self._pictures[key] = (visitor, picture)
        return key

    def get(self, key: str) -> str | None:
        held = self._pictures.get(key)
        return held[1] if held else None

    def of(self, visitor: str) -> list[str]:
        """The keys of ``visitor``'s pictures."""
        return [k for k, (v, _) in self._pictures.items() if v == visitor]

    def visitors(self) -> set[str]:
        """Whose pictures are kept."""
        return {v for v, _ in self._pictures.values()}

    def drop(self, visitor: str) -> int:
        """Forget every picture of ``visitor``; how many went."""
        gone = [k for k, (v, _) in self._pictures.items() if v == visitor]
        for k in gone:
            del self._pictures[k]
        return len(gone)

    def __len__(self) -> int:
        return len(self._pictures)
