"""The five experiments of paper §6.2 over generated test sets, and their aggregation.

Each (test set, strategy) run is one :func:`~mrtm.evaluation.simulation.simulate`; runs
are independent, so ``jobs > 1`` spreads them over processes (same results: every run
depends only on its seed and configuration). Per run we keep a :class:`RunSummary`:

* ``coverage``: the paper's (docs/results.md): relevant items heard over relevant items,
  summed over all participants, where an item is relevant to a participant when it is on
  one of their interests and a robot of the set knows its topic; ``participant_coverage``
  each participant's own share; ``coverage_strict``: the same over every item of the
  building on their interests; ``known_share``: relevant items over strictly relevant ones
  (the most ``coverage_strict`` can reach);
* ``curve``: at x = 0, 1/(n-1), ..., 1 of the items told (in time order, both robots),
  the relevant items heard so far over all relevant items (the y of Fig. 9 / Fig. 10, in
  the paper's metric);
* ``transfers``: participants moved between groups.

:func:`aggregate` averages the runs of a strategy over the sets.
"""
from __future__ import annotations

import logging
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from mrtm.evaluation.generator import SetConfig, generate_set
from mrtm.evaluation.simulation import experiment_names, SimConfig, TourResult, simulate

log = logging.getLogger(__name__)

__all__ = ["CURVE_POINTS", "RunSummary", "summarize", "run_one", "run_experiments",
           "aggregate", "curve_of"]

CURVE_POINTS = 21


@dataclass(frozen=True)
class RunSummary:
    """The figures of one simulated tour (picklable, no knowledge bases)."""
    seed: int
    strategy: str
    transfer_cost: float
    coverage: float
    coverage_strict: float
    known_share: float
    participant_coverage: tuple[float, ...]
    curve: tuple[float, ...]
    transfers: int
    participants: int
    items_told: int
    exchanges: int
    rerouted: int
    delta_bytes: int
    tours_shipped: int
    end_time_s: float
    tour_update_ms: float
    delta_update_ms: float | None
    wall_s: float


def curve_of(result: TourResult, points: int = CURVE_POINTS) -> tuple[float, ...]:
    """ContentGain share at ``points`` evenly spaced shares of the items told."""
    total = sum(len(r) for r in result.relevant.values())
    gains = [g for _, g in result.provided]
    n = len(gains)
    cum = [0]
    for g in gains:
        cum.append(cum[-1] + g)
    out = []
    for k in range(points):
        x = k / (points - 1)
        told = min(n, int(round(x * n)))
        out.append(cum[told] / total if total else 1.0)
    return tuple(out)


def summarize(result: TourResult, seed: int, cost: float, wall_s: float) -> RunSummary:
    """The RunSummary of one result."""
    per = tuple(result.coverage(p) for p in sorted(result.relevant))
    strict = sum(len(r) for r in result.relevant_strict.values())
    known = sum(len(r) for r in result.relevant.values()) / strict if strict else 1.0
    return RunSummary(seed, result.strategy, cost, result.pooled_coverage,
                      result.pooled(strict=True), known, per,
                      curve_of(result), len(result.transfers), len(result.relevant),
                      len(result.provided), result.exchanges, result.rerouted,
                      result.delta_bytes,
                      result.tours_shipped,
                      result.end_time,
                      statistics.fmean(result.update_ms) if result.update_ms else 0.0,
                      statistics.fmean(result.delta_ms) if result.delta_ms else None, wall_s)


def run_one(args: tuple[SetConfig, int, SimConfig]) -> RunSummary:
    """Generate the set of ``seed`` and simulate it (the unit of work of a process)."""
    config, seed, sim = args
    started = time.perf_counter()
    result = simulate(generate_set(config, seed), sim)
    return summarize(result, seed, sim.transfer_cost, time.perf_counter() - started)


def run_experiments(config: SetConfig, sets: int, seed: int,
                    sims: dict[str, SimConfig] | None = None, jobs: int = 1
                    ) -> dict[str, list[RunSummary]]:
    """Every named simulation configuration on ``sets`` sets (seeds seed, seed+1, ...).

    ``sims`` maps a result name to its SimConfig; the default is the five experiments
    with the default SimConfig."""
    if sims is None:
        sims = {name: SimConfig(strategy=name) for name in experiment_names()}
    work = [(config, seed + k, sim) for sim in sims.values() for k in range(sets)]
    if jobs > 1 and len(work) > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            done = list(pool.map(run_one, work, chunksize=1))
    else:
        done = [run_one(w) for w in work]
    out: dict[str, list[RunSummary]] = {}
    for name, chunk in zip(sims, (done[i:i + sets] for i in range(0, len(done), sets))):
        out[name] = chunk
    return out


def aggregate(runs: list[RunSummary]) -> dict:
    """A strategy's entry of results.json: coverage, transfers, curve, and extra fields."""
    n = len(runs)
    cov = [r.coverage for r in runs]
    curve = [[round(k / (CURVE_POINTS - 1), 4),
              round(statistics.fmean(r.curve[k] for r in runs), 4)]
             for k in range(CURVE_POINTS)]
    deltas = [r.delta_update_ms for r in runs if r.delta_update_ms is not None]
    strict = [r.coverage_strict for r in runs]
    entry = {
        "coverage": round(statistics.fmean(cov), 4),
        "coverage_strict": round(statistics.fmean(strict), 4),
        "transfers_per_participant": round(
            statistics.fmean(r.transfers / r.participants for r in runs), 4),
        "curve": curve,
        "coverage_sd": round(statistics.stdev(cov), 4) if n > 1 else 0.0,
        "coverage_per_set": [round(c, 4) for c in cov],
        "coverage_strict_per_set": [round(c, 4) for c in strict],
        "known_share": round(statistics.fmean(r.known_share for r in runs), 4),
        "participant_coverage_mean": round(
            statistics.fmean(statistics.fmean(r.participant_coverage) for r in runs), 4),
        "least_served_coverage": round(
            statistics.fmean(min(r.participant_coverage) for r in runs), 4),
        "curve_area": round(statistics.fmean(_area(r.curve) for r in runs), 4),
        "items_told": round(statistics.fmean(r.items_told for r in runs), 1),
        "exchanges": round(statistics.fmean(r.exchanges for r in runs), 2),
        "rerouted_stops": round(statistics.fmean(r.rerouted for r in runs), 2),
        "delta_bytes": round(statistics.fmean(r.delta_bytes for r in runs), 1),
        "tour_records_shipped_per_told": round(statistics.fmean(
            r.tours_shipped / r.items_told if r.items_told else 0.0 for r in runs), 3),
        "tour_length_s": round(statistics.fmean(r.end_time_s for r in runs), 1),
        "kb_tour_update_ms_avg": round(statistics.fmean(r.tour_update_ms for r in runs), 3),
        "kb_delta_update_ms_avg": round(statistics.fmean(deltas), 3) if deltas else None,
        "transfer_cost": runs[0].transfer_cost if runs else 0.0,
        "wall_s": round(sum(r.wall_s for r in runs), 2),
    }
    if entry["kb_delta_update_ms_avg"] is None:
        entry["kb_delta_update_ms_avg_why"] = "no delta was imported (no exchange, or no KB)"
    return entry


def _area(curve: tuple[float, ...]) -> float:
    """Trapezoid area under a curve sampled at even x in [0, 1]."""
    h = 1.0 / (len(curve) - 1)
    return sum((a + b) * h / 2 for a, b in zip(curve, curve[1:]))

