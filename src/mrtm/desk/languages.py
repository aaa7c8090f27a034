"""The languages Tank's desk speaks. Its sentences are gettext messages: English in the
code (the source), each other language in ``locale/LANG/LC_MESSAGES/mrtm_desk.po``,
compiled to ``.mo`` by ``make setup`` (``pybabel compile``). A word list (the answers
taken as yes, as no, as giving up) is one message, its words separated by commas, so a
translator gives each language its own words.
"""
from __future__ import annotations

import gettext
from pathlib import Path

from mrtm.core.languages import SOURCE, SPOKEN, catalogue, fold as plain

__all__ = ["DOMAIN", "LOCALE_DIR", "LANGUAGES", "SOURCE", "N_", "translation",
           "language_named", "words", "plain"]

DOMAIN = "mrtm_desk"
LOCALE_DIR = Path(__file__).resolve().parent / "locale"
#: The desk's languages (the team's, mrtm.core.languages): code -> the names a visitor may
#: give it, its own name and code among them, folded.
_OTHER_NAMES = {"en": ("inglés", "anglais"), "es": ("spanish", "castellano", "espagnol"),
                "fr": ("french", "francés")}
LANGUAGES = {code: frozenset(plain(n) for n in (name, code, *_OTHER_NAMES[code]))
             for code, name in SPOKEN.items()}


def N_(message: str) -> str:
    """Marks ``message`` for the catalogues; it is translated where it is said."""
    return message


def translation(language: str) -> gettext.NullTranslations:
    """The desk's catalogue of ``language`` (the source language's is the code's own);
    ConfigError for a language the desk does not speak or a catalogue not compiled."""
    return catalogue(DOMAIN, LOCALE_DIR, language)


def language_named(answer: str) -> str | None:
    """The language a visitor's answer names ("es", "Español", "french"), or None."""
    for word in plain(answer).replace(",", " ").split():
        for code, names in LANGUAGES.items():
            if word in names:
                return code
    return None


def words(catalogue: gettext.NullTranslations, message: str) -> frozenset[str]:
    """The words of a word-list message in ``catalogue``'s language, with the source
    language's (a visitor may answer "ok" in any of them), folded and without accents."""
    return frozenset(plain(w).strip() for text in (message, catalogue.gettext(message))
                     for w in text.split(",") if w.strip())
