"""The languages the team speaks, by code: what a visitor chooses at the desk, a guide
announces it speaks (its config's ``languages``) and a booking asks for
(``TourGuide.startTour``'s ``language``). The one list; each robot speaks some of it.
``fold`` is how what a visitor says is compared, in any of them."""
from __future__ import annotations

import unicodedata

__all__ = ["SPOKEN", "DEFAULT", "fold", "group_language"]

#: code -> the language's name in itself
SPOKEN = {"en": "English", "es": "español", "fr": "français"}
#: What a robot speaks when its config names nothing.
DEFAULT = ("en",)


def fold(text: str) -> str:
    """``text`` case-folded, without accents, its spaces single: "  Edificios  Antiguos"
    is "edificios antiguos", "Español" is "espanol"."""
    return " ".join("".join(c for c in unicodedata.normalize("NFKD", text.casefold())
                            if not unicodedata.combining(c)).split())


def group_language(chosen, spoken=DEFAULT) -> str:
    """The language a group is toured in: the one most of its members ``chosen`` (a tie:
    the first of the guide's ``spoken`` among them, then by code); with nobody, the guide's
    first."""
    chosen = list(chosen)
    if not chosen:
        return tuple(spoken)[0] if spoken else DEFAULT[0]
    order = {lang: i for i, lang in enumerate(spoken)}
    return min(set(chosen), key=lambda lang: (-chosen.count(lang), order.get(lang, len(order)),
                                              lang))
