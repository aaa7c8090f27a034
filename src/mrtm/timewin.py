"""Catalogue ``time`` values: float seconds since the epoch (UTC) in Python, ISO 8601 on LCM."""
from __future__ import annotations

from datetime import datetime, timezone

__all__ = ["to_iso", "from_iso"]


def to_iso(epoch: float) -> str:
    """``1323000000.5`` -> ``'2011-12-04T12:00:00.500000Z'``."""
    return datetime.fromtimestamp(epoch, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def from_iso(text: str) -> float:
    """Parse an ISO 8601 time; one without a zone is UTC. ValueError names the text."""
    try:
        parsed = datetime.fromisoformat(text.replace("Z", "+00:00").replace("z", "+00:00"))
    except (ValueError, AttributeError):
        raise ValueError(f"not an ISO 8601 time: {text!r}") from None
    if parsed.tzinfo is None:
        parsed = parsed.replace(tzinfo=timezone.utc)
    return parsed.timestamp()
