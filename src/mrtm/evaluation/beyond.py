"""Beyond the paper (its future work): more robots, larger groups, transfer cost, fairness.

* ``scale``: robots 2..10 (5 participants each) and groups of 10 and 20 (2 robots), for
  ordered, interests and others' knowledge: coverage, transfers per participant and the
  least-served participant's coverage.
* ``tradeoff``: the default setting with a transfer cost in the exchange decision
  (``choose_transfers(..., transfer_cost=c)``: a participant moves only when the peer
  offers more than ``c`` extra content items, or its guide has nothing left for it), for
  the knowledge-aware strategies; and
  the cheapest cost whose coverage is within 2 points of the best strategy's while
  needing at most half its transfers per participant, if there is one.

Plans read knowledge from the simulation's ledger (``SimConfig.knowledge="ledger"``),
which the tests check equal to the knowledge bases' inferred ``hasKnowledge``.
"""
from __future__ import annotations

import logging
from dataclasses import replace

from mrtm.evaluation.experiments import aggregate, run_experiments
from mrtm.evaluation.generator import SetConfig
from mrtm.evaluation.simulation import SimConfig

log = logging.getLogger(__name__)

__all__ = ["COSTS", "ROBOTS", "GROUPS", "scale", "tradeoff", "pick_tradeoff"]

COSTS = (0.0, 2.0, 5.0, 10.0, 20.0, 40.0, 80.0, 160.0)
ROBOTS = (2, 4, 6, 10)
GROUPS = (10, 20)
SCALE_STRATEGIES = ("ordered", "interests", "others_knowledge")


def _brief(entry: dict) -> dict:
    keep = ("coverage", "coverage_strict", "transfers_per_participant", "least_served_coverage",
            "participant_coverage_mean", "exchanges", "delta_bytes", "tour_length_s",
            "transfer_cost", "wall_s")
    return {k: entry[k] for k in keep}


def scale(base: SetConfig, sets: int, seed: int, jobs: int = 1,
          robots=ROBOTS, groups=GROUPS) -> dict:
    """{"robots": {strategy: {R: row}}, "groups": {strategy: {P: row}}}."""
    sims = {s: SimConfig(strategy=s, knowledge="ledger") for s in SCALE_STRATEGIES}
    out: dict = {"robots": {s: {} for s in sims}, "groups": {s: {} for s in sims}}
    for r in robots:
        runs = run_experiments(replace(base, robots=r, participants_per_robot=5), sets, seed,
                               sims, jobs)
        for s, rows in runs.items():
            out["robots"][s][r] = _brief(aggregate(rows))
        log.info("scale: %d robots done", r)
    for p in groups:
        runs = run_experiments(replace(base, robots=2, participants_per_robot=p), sets, seed,
                               sims, jobs)
        for s, rows in runs.items():
            out["groups"][s][p] = _brief(aggregate(rows))
        log.info("scale: groups of %d done", p)
    return out


def tradeoff(base: SetConfig, sets: int, seed: int, jobs: int = 1, costs=COSTS,
             strategies=("own_knowledge", "others_knowledge")) -> dict[str, list[dict]]:
    """{strategy: [row per transfer cost]} on the given setting."""
    sims = {f"{s}@{c:g}": SimConfig(strategy=s, transfer_cost=c, knowledge="ledger")
            for s in strategies for c in costs}
    runs = run_experiments(base, sets, seed, sims, jobs)
    out: dict[str, list[dict]] = {s: [] for s in strategies}
    for name, rows in runs.items():
        out[name.split("@")[0]].append(_brief(aggregate(rows)))
    return out


def pick_tradeoff(best: dict, points: dict[str, list[dict]], margin: float = 0.02) -> dict:
    """The lowest-transfer point within ``margin`` of ``best`` coverage with at most half
    its transfers per participant; ``found`` False (and the closest point) otherwise."""
    rows = [dict(r, strategy=s) for s, rs in points.items() for r in rs]
    limit = best["transfers_per_participant"] / 2
    ok = [r for r in rows if r["coverage"] >= best["coverage"] - margin
          and r["transfers_per_participant"] <= limit]
    if ok:
        pick = min(ok, key=lambda r: (r["transfers_per_participant"], -r["coverage"]))
        return {"found": True, **pick, "best_coverage": best["coverage"],
                "best_transfers_per_participant": best["transfers_per_participant"]}
    near = [r for r in rows if r["transfers_per_participant"] <= limit] or rows
    pick = max(near, key=lambda r: r["coverage"])
    return {"found": False, **pick, "best_coverage": best["coverage"],
            "best_transfers_per_participant": best["transfers_per_participant"],
            "found_why": f"no transfer cost kept coverage within {margin:.0%} of the best "
                         "with half its transfers; closest point given"}
