"""Short collector pauses beside a large, long-lived knowledge base.

CPython's cyclic garbage collector now and then traverses every tracked object of the
heap; with a knowledge base of a few hundred thousand facts that pause reached a second
inside one ``record_tour``. The facts never form reference cycles, so there is nothing
for the collector to find in them: every ``every`` new facts, :class:`HeapKeeper`
collects what is unfrozen (only what was allocated since the last time, so the pause is
bounded by ``every``, not by the heap) and then freezes it (``gc.freeze``: later
collections skip it). This is process-wide; ``KnowledgeBase(freeze_every=None)`` leaves
the collector alone. Objects frozen while alive and dropped later are freed by reference
counting as usual; a reference cycle dropped after being frozen stays until the next
full settle, which ``KnowledgeBase.compact`` does (a maintenance pause anyway).
"""
from __future__ import annotations

import gc
import time

__all__ = ["HeapKeeper", "settle"]


def settle(full: bool = False) -> float:
    """Collect the unfrozen heap (``full``: the whole heap, frozen part included, which
    frees cycles dropped since they were frozen), then freeze it; returns the ms spent."""
    started = time.perf_counter()
    if full:
        gc.unfreeze()
    gc.collect()
    gc.freeze()
    return (time.perf_counter() - started) * 1000.0


class HeapKeeper:
    """Settles the heap after every ``every`` new facts (None: never)."""

    def __init__(self, every: int | None = 10_000):
        if every is not None and every < 1:
            raise ValueError(f"freeze_every must be positive or None, got {every!r}")
        self.every = every
        self.pending = 0
        self.settles = 0

    def note(self, new_facts: int) -> None:
        if self.every is None:
            return
        self.pending += new_facts
        if self.pending >= self.every:
            self.pending = 0
            self.settles += 1
            settle()
