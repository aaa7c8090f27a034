"""Errors of the knowledge base; all are ``KbError``, itself an ``MrtmError``.

::

    KbError                 anything the knowledge base refuses
    ├── KbSyntaxError       malformed Turtle (``line`` is set when the parser gives it)
    ├── DeltaError          a malformed delta (``line`` and the offending text)
    ├── RuleError           a SWRL rule in the ontology that cannot be compiled
    └── QueryError          a SPARQL query that does not parse or is not a SELECT

Whenever one of these is raised by an update, the knowledge base is unchanged.
"""
from __future__ import annotations

from mrtm.core.errors import MrtmError

__all__ = ["KbError", "KbSyntaxError", "DeltaError", "RuleError", "QueryError"]


class KbError(MrtmError):
    """The knowledge base refused an input; ``line`` names the line when known."""

    def __init__(self, text: str = "", line: int | None = None):
        super().__init__(text)
        self.line = line


class KbSyntaxError(KbError):
    """Malformed Turtle."""


class DeltaError(KbError):
    """A malformed delta."""


class RuleError(KbError):
    """A SWRL rule that cannot be compiled."""


class QueryError(KbError):
    """A SPARQL query that cannot be answered."""
