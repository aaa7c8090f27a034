"""Topics as visitors name them: SKOS ``prefLabel`` and ``altLabel`` per language
(``ontologies/topics.ttl``). ``topic("old buildings", "en")`` is ``"architecture"``;
``name("research", "es")`` is ``"investigación"``. Matching folds case and accents and
takes a close spelling, or a label said among other words ("the people who work here"); a
topic without a label in a language is named by its English label, then its id."""
from __future__ import annotations

import difflib
from functools import lru_cache
from pathlib import Path

from mrtm.core.languages import fold as _fold
from mrtm.paths import ontology_path

__all__ = ["TopicLabels", "TOPICS_FILE"]

TOPICS_FILE = ontology_path("topics.ttl")
_GT = "http://example.org/mrtm/guided_tour#"


class TopicLabels:
    """``preferred``: language -> topic -> label; ``words``: language -> folded word ->
    topic (preferred and other labels)."""

    def __init__(self, preferred: dict[str, dict[str, str]],
                 words: dict[str, dict[str, str]]):
        self.preferred = preferred
        self.words = words

    @classmethod
    def load(cls, path: str | Path = TOPICS_FILE) -> "TopicLabels":
        """The labels of a Turtle file, read once a process (its desks and guides share
        them; none changes them)."""
        return _load(str(Path(path).resolve()))

    def name(self, topic: str, language: str) -> str:
        """How ``topic`` is said in ``language``."""
        for lang in (language, "en"):
            label = self.preferred.get(lang, {}).get(topic)
            if label:
                return label
        return topic

    def topic(self, said: str, language: str, among) -> str | None:
        """The topic of ``among`` that ``said`` names in ``language`` (or in English, or by
        its id), or None."""
        among = set(among)
        folded = _fold(said)
        table = {w: t for lang in ("en", language)
                 for w, t in self.words.get(lang, {}).items() if t in among}
        table.update({_fold(t): t for t in among})
        if folded in table:
            return table[folded]
        close = difflib.get_close_matches(folded, [w for w in table if len(w) > 1], 1, 0.75)
        if close:
            return table[close[0]]
        padded = f" {folded} "            # a label said among other words, longest first
        for word in sorted(table, key=len, reverse=True):
            if len(word) > 2 and f" {word} " in padded:
                return table[word]
        return None


@lru_cache(maxsize=None)
def _load(path: str) -> TopicLabels:
    from rdflib import Graph
    from rdflib.namespace import SKOS
    graph = Graph().parse(path, format="turtle")
    preferred: dict[str, dict[str, str]] = {}
    words: dict[str, dict[str, str]] = {}
    for prop in (SKOS.prefLabel, SKOS.altLabel):
        for s, _, label in graph.triples((None, prop, None)):
            topic = str(s)[len(_GT):] if str(s).startswith(_GT) else str(s)
            language = label.language or "en"
            if prop == SKOS.prefLabel:
                preferred.setdefault(language, {})[topic] = str(label)
            words.setdefault(language, {})[_fold(str(label))] = topic
    return TopicLabels(preferred, words)
