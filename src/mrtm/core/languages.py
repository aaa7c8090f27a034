"""The languages the team speaks, by code: what a visitor chooses at the desk, a guide
announces it speaks (its config's ``languages``) and a booking asks for
(``TourGuide.startTour``'s ``language``). The one list; each robot speaks some of it."""
from __future__ import annotations

from .errors import BadArguments

__all__ = ["SPOKEN", "check_language"]

#: code -> the language's name in itself
SPOKEN = {"en": "English", "es": "español", "fr": "français"}


def check_language(code: str, where: str) -> str:
    """``code`` when it is one of SPOKEN ("" too: no language asked for); BadArguments
    naming ``where`` otherwise."""
    if code and code not in SPOKEN:
        raise BadArguments(f"{where}: {code[:16]!r} is not a language the team speaks "
                           f"({', '.join(SPOKEN)})")
    return code
