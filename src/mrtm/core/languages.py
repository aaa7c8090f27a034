"""The languages the team speaks, by code: what a visitor chooses at the desk, a guide
announces it speaks (its config's ``languages``) and a booking asks for
(``TourGuide.startTour``'s ``language``). The one list; each robot speaks some of it.
``fold`` is how what a visitor says is compared, in any of them."""
from __future__ import annotations

import gettext
import unicodedata
from pathlib import Path

from mrtm.core.errors import ConfigError

__all__ = ["SPOKEN", "DEFAULT", "SOURCE", "fold", "group_language", "catalogue"]

#: code -> the language's name in itself
SPOKEN = {"en": "English", "es": "español", "fr": "français"}
#: What a robot speaks when its config names nothing.
DEFAULT = ("en",)
#: The language of the sentences in the code (the gettext source language).
SOURCE = "en"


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


def catalogue(domain: str, folder: Path, language: str) -> gettext.NullTranslations:
    """The gettext catalogue of ``domain`` in ``language`` (``folder/LANG/LC_MESSAGES/
    DOMAIN.mo``; the source language's is the code's own); ConfigError for a language the
    team does not speak or a catalogue not compiled."""
    if language not in SPOKEN:
        raise ConfigError(f"the team speaks {', '.join(SPOKEN)}, not {language!r}")
    if language == SOURCE:
        return gettext.NullTranslations()
    try:
        return gettext.translation(domain, folder, languages=[language])
    except OSError:
        raise ConfigError(f"the {language} catalogue of {domain} is not compiled "
                          f"({folder}/{language}/LC_MESSAGES/{domain}.mo): run make "
                          "setup") from None
