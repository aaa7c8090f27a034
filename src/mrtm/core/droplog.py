"""Rate-limited logging of dropped or refused input, so a flood of bad messages cannot flood
the log: the first of each reason is logged, later ones are counted and summarised in one
line per period."""
from __future__ import annotations

import logging
import threading
import time
from collections import Counter
from typing import Callable

__all__ = ["DropLog"]


class DropLog:
    """``note(reason, fmt, *args)`` logs the first drop of each ``reason`` at ``level``;
    the rest are summarised ("N more ... in the last P s: reason n, ...") at most once a
    ``period_s``, on the next note or ``flush``. Callers clip the values they pass."""

    def __init__(self, logger: logging.Logger, what: str, period_s: float = 10.0,
                 level: int = logging.WARNING, clock: Callable[[], float] = time.monotonic):
        self.logger = logger
        self.what = what
        self.period_s = period_s
        self.level = level
        self.clock = clock
        self._seen: set[str] = set()
        self._pending: Counter = Counter()
        self._since = clock()
        self._lock = threading.Lock()

    def note(self, reason: str, fmt: str, *args) -> None:
        with self._lock:
            first = reason not in self._seen
            if first:
                self._seen.add(reason)
            else:
                self._pending[reason] += 1
        if first:
            self.logger.log(self.level, fmt + " (later ones are summarised)", *args)
        self.flush()

    def flush(self, force: bool = False) -> None:
        """Log the summary if a period has passed since the last one (or ``force``)."""
        now = self.clock()
        with self._lock:
            if not self._pending or (not force and now - self._since < self.period_s):
                return
            counts, self._pending = self._pending, Counter()
            since, self._since = self._since, now
        self.logger.log(self.level, "%d more %s in the last %.0f s: %s", sum(counts.values()),
                        self.what, now - since,
                        ", ".join(f"{r} {n}" for r, n in counts.most_common()))
