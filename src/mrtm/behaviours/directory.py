"""Directory.people2office: a person -> office table read from YAML, asked the way a visitor
asks a receptionist.

A name is looked up as a receptionist hears it: letter case, spacing, accents, punctuation
and a title ("Dr", "Prof") aside. The first of these that matches anyone decides:

1. the whole name ("manuela veloso");
2. every word of it is a word of the person's name, in any order, an initial for a word
   ("Veloso", "manuela", "M. Veloso");
3. every word starts a word of the person's name, three letters or more ("Manu");
4. a close spelling (difflib's ratio at least ``CLOSE``, of the whole name or word by
   word: "Manuela Velosso", "Simons").

One person found: their office. Several: Ambiguous (code 13), whose text offers them
(``Did you mean "Manuel Ruiz" or "Manuela Veloso"?``), so every caller, on Tank or a CoBot,
can ask again with one of them. No one: NotFound (code 12). Both texts are sentences a
visitor may be shown (docs/protocol.md, "The directory").
"""
from __future__ import annotations

import difflib
import re
import unicodedata
from pathlib import Path

import yaml

from mrtm.core.errors import Ambiguous, BadArguments, ConfigError, NotFound, clip

__all__ = ["Directory", "fold"]

#: difflib ratio from which a spelling is close.
CLOSE = 0.8
#: Close spellings within this of the best are offered with it; alone, the best is the one.
MARGIN = 0.1
#: At most this many candidates are offered.
MAX_CANDIDATES = 5
#: Longer names (in characters) are only looked up whole.
LONGEST = 100
#: Words of a name a receptionist does not need.
TITLES = frozenset({"dr", "doctor", "prof", "professor", "mr", "mrs", "ms", "miss", "sir"})


def fold(text: str) -> str:
    """``text`` as it is compared: accents dropped, case folded, apostrophes dropped, any
    other run of non-alphanumerics one space."""
    plain = "".join(c for c in unicodedata.normalize("NFKD", text)
                    if not unicodedata.combining(c))
    plain = re.sub(r"['\u2019]", "", plain.casefold())
    return " ".join(re.sub(r"[\W_]+", " ", plain).split())


class Directory:
    """The people2office behaviour over a fixed table."""

    def __init__(self, offices: dict[str, str]):
        self._people: dict[str, tuple[str, str]] = {}      # folded name -> (name, office)
        self._words: dict[str, list[str]] = {}              # folded name -> its words
        for name, office in offices.items():
            key = fold(name)
            if not key or '"' in name:
                raise ValueError(f"{name!r}: a name needs letters and no double quote")
            if key in self._people:
                raise ValueError(f"{name!r} and {self._people[key][0]!r} are one name")
            self._people[key] = (" ".join(name.split()), office)
            self._words[key] = key.split()

    @classmethod
    def load(cls, path) -> "Directory":
        """Read ``offices: {person: office}``; ConfigError names the file and the entry."""
        path = Path(path)
        data = yaml.safe_load(path.read_text()) or {}
        offices = data.get("offices") if isinstance(data, dict) else None
        if not isinstance(offices, dict):
            raise ConfigError(f"{path}: key 'offices' must map person names to offices")
        for name, office in offices.items():
            if not isinstance(office, str) or not office:
                raise ConfigError(f"{path}: offices.{name}: office must be a non-empty string")
        try:
            return cls({str(k): v for k, v in offices.items()})
        except ValueError as exc:
            raise ConfigError(f"{path}: offices: {exc}") from None

    def people2office(self, personName: str) -> dict:
        """``{"office": ..., "person": ...}`` of the one person ``personName`` means (their
        name as the directory writes it: "Reid Simmmons" is Reid Simmons); Ambiguous offering
        the candidates when it may mean several, NotFound when no one, BadArguments for an
        empty name."""
        if not personName.strip():
            raise BadArguments("Directory.people2office: the person's name is empty")
        found = self.lookup(personName)
        if len(found) == 1:
            return {"office": self._people[fold(found[0])][1], "person": found[0]}
        if found:
            raise Ambiguous.offering(found[:MAX_CANDIDATES])
        raise NotFound(f"No one called {clip(personName.strip())!r} is in the directory.")

    def lookup(self, personName: str) -> list[str]:
        """The directory's names ``personName`` may mean, best first (module docstring)."""
        query = fold(personName)
        if query in self._people:
            return [self._people[query][0]]
        if len(query) > LONGEST:
            return []
        words = [w for w in query.split() if w not in TITLES] or query.split()
        for matches in (_is_word, _starts_word):
            found = sorted(self._people[key][0] for key, tokens in self._words.items()
                           if all(matches(w, tokens) for w in words))
            if found:
                return found
        return self._close(" ".join(words), words)

    def _close(self, query: str, words: list[str]) -> list[str]:
        scored = []
        for key, tokens in self._words.items():
            by_word = min(max(_ratio(w, t) for t in tokens) for w in words)
            score = max(_ratio(query, key), by_word)
            if score >= CLOSE:
                scored.append((score, self._people[key][0]))
        scored.sort(key=lambda s: (-s[0], s[1]))
        return [name for score, name in scored if score > scored[0][0] - MARGIN]

    def __len__(self):
        return len(self._people)


def _is_word(word: str, tokens: list[str]) -> bool:
    return word in tokens or (len(word) == 1 and any(t[0] == word for t in tokens))


def _starts_word(word: str, tokens: list[str]) -> bool:
    return len(word) >= 3 and any(t.startswith(word) for t in tokens)


def _ratio(a: str, b: str) -> float:
    """difflib's ratio, or 0 when its cheap upper bounds are already below ``CLOSE``."""
    m = difflib.SequenceMatcher(None, a, b, autojunk=False)
    if m.real_quick_ratio() < CLOSE or m.quick_ratio() < CLOSE:
        return 0.0
    return m.ratio()
