"""The knowledge base's rdflib graph as a view: an rdflib Store over the engine's indexes.

The facts live once, in the incremental engine (``mrtm.kb.engine``); SPARQL reads them
through this store, with no second copy. Facts that the knowledge base keeps in compact
form instead of as triples are served beside them by *providers* (objects with a
``match(s, p, o)`` generator): ``hasTourKnowledge`` of the peers, from the version vectors
(``mrtm.kb.tourlog``), and what summarised participants know (``mrtm.kb.summary``). The
graph is read-only: updates go through ``KnowledgeBase.add`` / ``remove``, which keep the
closure.
"""
from __future__ import annotations

from rdflib.plugins.stores.memory import SimpleMemory

from mrtm.kb.errors import KbError

__all__ = ["EngineStore"]


class EngineStore(SimpleMemory):
    """Triples of ``engine`` plus those of each provider (deduplicated)."""

    def __init__(self, engine, providers=()):
        super().__init__()
        self.engine = engine
        self.providers = list(providers)

    def triples(self, triple_pattern, context=None):
        s, p, o = triple_pattern
        none = iter(())
        for t in self.engine.match(s, p, o):
            yield t, none
        for provider in self.providers:
            for t in provider.match(s, p, o):
                if t not in self.engine.facts:
                    yield t, none

    def __len__(self, context=None) -> int:
        return len(self.engine.facts) + sum(
            1 for provider in self.providers for t in provider.match(None, None, None)
            if t not in self.engine.facts)

    def contexts(self, triple=None):
        return iter(())

    def _read_only(self, *args, **kwargs):
        raise KbError("the knowledge base's graph is read-only: update it through "
                      "KnowledgeBase.add / remove")

    add = addN = remove = _read_only
