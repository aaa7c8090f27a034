"""Bids: a tour booked with the guide that offers the group the most (TourGuide.quote).

Every free guide that speaks the group's language is asked for a quote at once; each
answers what it offers: ``coverage``, the share (per mille) of the building's content on
the group's interests, in its language, that the guide can tell; and ``arrival``, when it
can be at the meeting place. A guide that has not answered by the quote's deadline is
passed over. The best quote, by the rule of the caller's bridge config (``bids:``):

* ``coverage`` (the default): the highest coverage; quotes within ``tie_permille`` of it
  are tied and go to the earliest arrival, then robot id (string order).
* ``wait``: the earliest arrival (within ``tie_s``); ties to the highest coverage, then
  robot id.
* ``score``: the highest ``coverage - per_minute * minutes of wait``; ties to robot id.

Waits count from the window's ``start`` (when the group is ready), on the caller's clock,
which the guide's behaviours share (a demo's simulated day). A quote is untrusted: one
whose fields are out of range is dropped (``check_quote``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from .errors import ConfigError

__all__ = ["RULES", "BidRule", "Quote", "best", "check_quote", "parse_rule", "offered"]

RULES = ("coverage", "wait", "score")
#: How far before the window's start an arrival may be (clocks differ a little), seconds.
EARLY_S = 60.0


@dataclass(frozen=True)
class Quote:
    """One guide's quote: who, per mille of coverage, arrival (epoch seconds)."""
    guide: str
    coverage: int
    arrival: float


@dataclass(frozen=True)
class BidRule:
    """How the best quote is chosen (module docstring)."""
    rule: str = "coverage"
    tie_permille: int = 0
    tie_s: float = 0.0
    per_minute: float = 10.0

    def __post_init__(self):
        if self.rule not in RULES:
            raise ConfigError(f"bids rule {self.rule!r}: one of {', '.join(RULES)}")

    def key(self, q: Quote, start: float, top_coverage: int, first_arrival: float) -> tuple:
        wait = max(0.0, q.arrival - start)
        if self.rule == "coverage":
            tied = q.coverage >= top_coverage - self.tie_permille
            return (not tied, wait if tied else -q.coverage, q.guide)
        if self.rule == "wait":
            tied = q.arrival <= first_arrival + self.tie_s
            return (not tied, -q.coverage if tied else wait, q.guide)
        return (-(q.coverage - self.per_minute * wait / 60.0), q.guide)


def offered(contents, topics, interests, language: str | None = None) -> int:
    """A quote's coverage: per mille of ``contents`` on ``interests`` (told in
    ``language``; None: every item counts) that are on ``topics``; 0 when none is."""
    relevant = [c for c in contents
                if c.topic in interests and (language is None or language in c.languages)]
    told = sum(1 for c in relevant if c.topic in topics)
    return round(1000 * told / len(relevant)) if relevant else 0


def check_quote(robot: str, reply: Mapping, start: float, end: float) -> Quote | None:
    """The quote ``robot`` answered for the window ``start``-``end``, or None when it is
    not one: another robot named, coverage outside 0-1000, an arrival more than EARLY_S
    before the window or after its end."""
    try:
        coverage = int(reply["coverage"])
        arrival = float(reply["arrival"])
    except (KeyError, TypeError, ValueError):
        return None
    if str(reply.get("guide", "")) != robot or not 0 <= coverage <= 1000 \
            or not start - EARLY_S <= arrival <= end:
        return None
    return Quote(robot, coverage, arrival)


def best(quotes: list[Quote], rule: BidRule, start: float) -> Quote | None:
    """The winning quote by ``rule``, waits counted from ``start`` (None: no quote)."""
    if not quotes:
        return None
    top = max(q.coverage for q in quotes)
    first = min(q.arrival for q in quotes)
    return min(quotes, key=lambda q: rule.key(q, start, top, first))


def parse_rule(data, where: str) -> BidRule:
    """A ``bids:`` mapping of a config (``{rule: coverage, tie_permille: 50}``)."""
    if data is None:
        return BidRule()
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: a mapping such as {{rule: coverage}}")
    known = {"rule", "tie_permille", "tie_s", "per_minute"}
    for key in data:
        if key not in known:
            raise ConfigError(f"{where}.{key}: unknown key (known: {', '.join(sorted(known))})")
    for key in known - {"rule"}:
        value = data.get(key, 0)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
            raise ConfigError(f"{where}.{key}: a number at least 0, not {value!r}")
    try:
        return BidRule(str(data.get("rule", "coverage")), int(data.get("tie_permille", 0)),
                       float(data.get("tie_s", 0.0)), float(data.get("per_minute", 10.0)))
    except ConfigError as exc:
        raise ConfigError(f"{where}.rule: {exc}") from None
