"""Latency summaries as results.md writes them, and process memory."""
from __future__ import annotations

import statistics
import time
from pathlib import Path


def run_timed(threads) -> float:
    """Start the threads, wait for them all; the seconds that took."""
    t0 = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.monotonic() - t0


def rss_mb(pid: int) -> float:
    """Resident memory of a process, in MB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return 0.0


def summary_ms(samples_s: list[float]) -> dict:
    """``{"p50", "p99", "n"}`` in milliseconds from samples in seconds."""
    if not samples_s:
        return {"p50": None, "p99": None, "n": 0}
    ms = sorted(s * 1000.0 for s in samples_s)
    p99 = ms[min(len(ms) - 1, int(round(0.99 * (len(ms) - 1))))]
    return {"p50": round(statistics.median(ms), 3), "p99": round(p99, 3), "n": len(ms)}
