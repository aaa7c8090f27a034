"""The evaluation over several seeds, and the paper's relations read on each.

Seed k of K is one evaluation as the paper ran it: ``sets`` test sets, the sets of
generator seeds ``seed + k * sets`` to ``seed + (k + 1) * sets - 1``; seed 0 is the
one-seed run. ``relations`` is the one definition of the paper's claims (§6.2, Fig. 9 and
Fig. 10) on one evaluation; ``summarize`` gives, per strategy, the mean, standard deviation,
minimum and maximum over the seeds of each seed's figures, and for each relation the share
of the seeds on which it holds.
"""
from __future__ import annotations

import statistics

from mrtm.evaluation.experiments import RunSummary, aggregate

__all__ = ["RELATIONS", "GAPS", "relations", "targets", "blocks", "spread", "summarize",
           "format_table"]

#: The paper's relations, by the name results.json gives them.
RELATIONS = {
    "ordered_above_random": "ordered's curve on or above random's at every point (Fig. 9)",
    "interests_over_ordered": "exchange by interests above ordered (paper: +10 points)",
    "own_knowledge_over_interests": "own knowledge above interests (paper: +8 points)",
    "others_knowledge_over_interests": "others' knowledge above interests (paper: +9 points)",
    "best_knowledge_ge_90": "the better of own and others' knowledge at 90% or more "
                            "(paper: 90%)",
}

#: Coverage differences the paper gives a figure for: name -> (minuend, subtrahend).
GAPS = {"interests_minus_ordered": ("interests", "ordered"),
        "own_knowledge_minus_interests": ("own_knowledge", "interests"),
        "others_knowledge_minus_interests": ("others_knowledge", "interests")}

_KNOWLEDGE = ("own_knowledge", "others_knowledge")
_FIGURES = ("coverage", "coverage_strict", "transfers_per_participant",
            "least_served_coverage")


def _best(strategies: dict) -> str:
    return max(_KNOWLEDGE, key=lambda k: strategies[k]["coverage"])


def relations(strategies: dict) -> dict[str, bool]:
    """Whether each of RELATIONS holds on one evaluation (results.json's ``strategies``)."""
    cov = {k: v["coverage"] for k, v in strategies.items()}
    return {
        "ordered_above_random": all(o[1] >= r[1] - 1e-9 for o, r in zip(
            strategies["ordered"]["curve"], strategies["random"]["curve"])),
        "interests_over_ordered": cov["interests"] > cov["ordered"],
        "own_knowledge_over_interests": cov["own_knowledge"] > cov["interests"],
        "others_knowledge_over_interests": cov["others_knowledge"] > cov["interests"],
        "best_knowledge_ge_90": cov[_best(strategies)] >= 0.90,
    }


def targets(strategies: dict) -> dict:
    """results.json's ``targets``: the relations, the gaps and the best strategy."""
    cov = {k: v["coverage"] for k, v in strategies.items()}
    best = _best(strategies)
    return {"best_knowledge_strategy": best,
            "best_knowledge_coverage": cov[best],
            **{name: round(cov[a] - cov[b], 4) for name, (a, b) in GAPS.items()},
            "ordered_area_minus_random_area": round(strategies["ordered"]["curve_area"]
                                                    - strategies["random"]["curve_area"], 4),
            **relations(strategies)}


def blocks(runs: dict[str, list[RunSummary]], sets: int) -> list[dict[str, list[RunSummary]]]:
    """Each seed's runs: ``runs`` (every strategy over the seeds' sets, in set order) cut
    into blocks of ``sets``."""
    n = len(next(iter(runs.values())))
    if n % sets:
        raise ValueError(f"{n} runs are not whole blocks of {sets} sets")
    return [{name: rows[i:i + sets] for name, rows in runs.items()} for i in range(0, n, sets)]


def spread(values: list[float]) -> dict:
    """Mean, standard deviation (0 for one value), minimum and maximum."""
    return {"mean": round(statistics.fmean(values), 4),
            "sd": round(statistics.stdev(values), 4) if len(values) > 1 else 0.0,
            "min": round(min(values), 4), "max": round(max(values), 4)}


def summarize(runs: dict[str, list[RunSummary]], sets: int, seed: int) -> dict:
    """results.json's ``seeds``: per seed its coverage, gaps and relations; per strategy
    the spread of its figures; per relation the share of seeds on which it holds."""
    per_seed = []
    for k, block in enumerate(blocks(runs, sets)):
        strategies = {name: aggregate(rows) for name, rows in block.items()}
        t = targets(strategies)
        per_seed.append({
            "seed": seed + k * sets, "set_seeds": [seed + k * sets, seed + (k + 1) * sets - 1],
            **{f: {name: s[f] for name, s in strategies.items()} for f in _FIGURES},
            "gaps": {name: t[name] for name in GAPS},
            "best_knowledge_strategy": t["best_knowledge_strategy"],
            "relations": {name: t[name] for name in RELATIONS}})
    k = len(per_seed)
    return {
        "seeds": k, "sets_per_seed": sets,
        "strategies": {name: {f: spread([s[f][name] for s in per_seed]) for f in _FIGURES}
                       for name in runs},
        "gaps": {name: spread([s["gaps"][name] for s in per_seed]) for name in GAPS},
        "relations": {name: {"holds": sum(s["relations"][name] for s in per_seed), "of": k,
                             "share": round(sum(s["relations"][name] for s in per_seed) / k, 4),
                             "what": what} for name, what in RELATIONS.items()},
        "per_seed": per_seed,
    }


def format_table(summary: dict, labels) -> str:
    """The seeds' table as the CLI prints it (and the README shows it)."""
    k = summary["seeds"]
    lines = [f"over {k} seeds of {summary['sets_per_seed']} sets: coverage (the paper's "
             "metric) mean, sd [min, max]; strict; transfers per participant",
             f"{'strategy':34s} {'coverage':>8s} {'sd':>4s} {'[min, max]':>14s} "
             f"{'strict':>7s} {'sd':>4s} {'transfers':>9s}"]
    for name, s in summary["strategies"].items():
        c = s["coverage"]
        lines.append(f"{labels(name):34s} {100 * c['mean']:7.1f}% {100 * c['sd']:4.1f} "
                     f"[{100 * c['min']:5.1f}, {100 * c['max']:5.1f}] "
                     f"{100 * s['coverage_strict']['mean']:6.1f}% "
                     f"{100 * s['coverage_strict']['sd']:4.1f} "
                     f"{s['transfers_per_participant']['mean']:9.2f}")
    for name, g in summary["gaps"].items():
        lines.append(f"{name:34s} {100 * g['mean']:+6.1f} points [{100 * g['min']:+.1f}, "
                     f"{100 * g['max']:+.1f}]")
    for name, r in summary["relations"].items():
        lines.append(f"{name:34s} holds on {r['holds']}/{r['of']} seeds: {r['what']}")
    return "\n".join(lines)
