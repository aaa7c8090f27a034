"""What a tour guide says in its own words, in the group's language: gettext messages,
English in the code, each other language in ``locale/LANG/LC_MESSAGES/mrtm_guide.po``,
compiled by ``make setup`` as the desk's are (mrtm.desk.languages). A topic is named by its
label in the language (mrtm.semantic.labels); a content item's text is its own
(``Content.text``)."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from mrtm.core.languages import catalogue

__all__ = ["DOMAIN", "LOCALE_DIR", "SENTENCES", "sentence"]

DOMAIN = "mrtm_guide"
LOCALE_DIR = Path(__file__).resolve().parent / "locale"


def N_(message: str) -> str:
    """Marks ``message`` for the catalogues; it is translated where it is said."""
    return message


#: key -> the sentence in the source language, its {fields} filled where it is said
SENTENCES = {
    "origin": N_("{name}, where are you from?"),
    "city": N_("{name}, which city were you born in?"),
    "topic": N_("Let us talk about {topic}."),
    "item": N_("This is {item}."),
}


@lru_cache(maxsize=None)
def _catalogue(language: str):
    return catalogue(DOMAIN, LOCALE_DIR, language)


def sentence(key: str, language: str, **fields) -> str:
    """Sentence ``key`` in ``language``, its fields filled; ConfigError for a language
    without a compiled catalogue."""
    return _catalogue(language).gettext(SENTENCES[key]).format(**fields)
