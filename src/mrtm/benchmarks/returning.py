"""The ``returning`` part of results/bench.json: what one guide keeps of returning
visitors over a month of a team of 20 guides (``mrtm.tour.history``).

The month of the ``scale`` part: 20 guides, 400 items told each a day to two groups of 5
(200 items a group), 30 days; here every visitor chose to be remembered (the worst case:
6,000 returning visitors). One guide hears every item any guide told (as it does on
``MRTM_GUIDE_RECORD``) and notes it in its history. Measured: the history's memory at the
month's end (tracemalloc, current), the time a record takes to note (median over the
month, in a run of its own without tracing), and, in the same run, the same month kept as the plain mapping the history first
was (visitor -> {content id: guide}) as the baseline.
"""
from __future__ import annotations

import gc
import statistics
import time
import tracemalloc

from mrtm.tour.history import ReturnHistory

__all__ = ["run"]

GUIDES, DAYS, ITEMS_A_DAY, GROUP = 20, 30, 400, 5
CONTENT = 400            # distinct items of the building (the generated set has about so many)


class _Plain:
    """The baseline: visitor -> {content id: guide}."""

    def __init__(self):
        self._heard: dict[str, dict[str, str]] = {}

    def heard(self, members, content, guide, now):
        for pid in members:
            self._heard.setdefault(pid, {}).setdefault(content, guide)


def _month(history, traced: bool) -> tuple[float, float, int]:
    """(MB kept at the end when ``traced``, median microseconds a record when not: tracing
    slows every allocation, visitors)."""
    gc.collect()
    if traced:
        tracemalloc.start()
    base = tracemalloc.get_traced_memory()[0] if traced else 0
    times = []
    visitors = set()
    for day in range(DAYS):
        for g in range(GUIDES):
            guide = f"cobot{g + 1:02d}"
            for group in range(2):
                members = tuple(f"r-{day:04x}{g:04x}{group:04x}{k:04x}" for k in range(GROUP))
                visitors.update(members)
                for i in range(ITEMS_A_DAY // 2):
                    content = f"C{(g * 37 + group * 101 + i) % CONTENT:05d}"
                    t0 = time.perf_counter()
                    history.heard(members, content, guide, day * 86400.0 + i * 90.0)
                    times.append(time.perf_counter() - t0)
    gc.collect()
    kept = tracemalloc.get_traced_memory()[0] - base if traced else 0
    if traced:
        tracemalloc.stop()
    return kept / 1e6, statistics.median(times) * 1e6, len(visitors)


def run() -> dict:
    history_mb, _, visitors = _month(ReturnHistory(), traced=True)
    _, history_us, _ = _month(ReturnHistory(), traced=False)
    plain_mb, _, _ = _month(_Plain(), traced=True)
    _, plain_us, _ = _month(_Plain(), traced=False)
    return {"visitors": visitors, "items_each": ITEMS_A_DAY // 2, "guides": GUIDES,
            "days": DAYS, "history_mb": round(history_mb, 2),
            "record_us_p50": round(history_us, 2),
            "baseline_plain_mb": round(plain_mb, 2), "baseline_record_us_p50": round(plain_us, 2)}
