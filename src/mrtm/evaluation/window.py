"""Where the strategies stand against the best possible: the detail rule, and a tour window.

``detail_rule``: the best strategy again with every detail told (``detail_threshold=0``):
how much of its distance to the bound is the planner's rule (Eq. 1) of telling details
only where half the group wants them, and what it costs in tour length.

``windows``: every experiment with no stop started after W (``SimConfig.max_time_s``),
on the evaluation's sets, against the bounds with the same window
(``mrtm.evaluation.bound``). The bound leaves travel out, so it is far above any route a
guide can drive; ``told_per_guide`` against ``items_per_guide`` says how much.
The runs they add plan from the simulation's ledger (the same plans as the knowledge bases', tested).
"""
from __future__ import annotations

import statistics

from mrtm.evaluation import bound
from mrtm.evaluation.experiments import run_experiments
from mrtm.evaluation.generator import SetConfig
from mrtm.evaluation.simulation import SimConfig, experiment_names

__all__ = ["detail_rule", "windows"]


def _mean(rows, key) -> float:
    return statistics.fmean(getattr(r, key) for r in rows)


def detail_rule(config: SetConfig, sets: int, seed: int, strategy: str, rule: list,
                jobs: int = 1) -> dict:
    """``strategy`` without the detail rule on sets ``seed``.. ``seed+sets-1``, beside
    ``rule``, its RunSummary list with the rule on the same sets."""
    sims = {"all_details": SimConfig(strategy=strategy, knowledge="ledger",
                                     detail_threshold=0.0)}
    got = run_experiments(config, sets, seed, sims, jobs)
    return {"strategy": strategy,
            "coverage": round(_mean(rule, "coverage"), 4),
            "coverage_all_details": round(_mean(got["all_details"], "coverage"), 4),
            "tour_length_s": round(_mean(rule, "end_time_s"), 1),
            "tour_length_all_details_s": round(_mean(got["all_details"], "end_time_s"), 1)}


def windows(config: SetConfig, sets: int, seed: int, minutes: list[float],
            jobs: int = 1) -> dict:
    """For each window (minutes), every experiment's coverage and items told per guide,
    and the bounds with that window, on sets ``seed`` .. ``seed+sets-1``."""
    out = {}
    for m in minutes:
        w = 60.0 * m
        sims = {n: SimConfig(strategy=n, knowledge="ledger", max_time_s=w)
                for n in experiment_names()}
        runs = run_experiments(config, sets, seed, sims, jobs)
        best = bound.evaluate(config, runs, sets, jobs, window_s=w)
        out[f"{m:g}"] = {
            "window_s": w,
            "strategies": {n: {"coverage": round(_mean(rows, "coverage"), 4),
                               "told_per_guide": round(statistics.fmean(
                                   r.items_told / config.robots for r in rows), 1),
                               "share_of_best": best["strategies"][n]["share_of_best"],
                               "share_of_own_bound":
                                   best["strategies"][n]["share_of_own_bound"]}
                           for n, rows in runs.items()},
            "bound": {k: {"coverage": v["coverage"], "exact_sets": v["exact_sets"],
                          "solve_s_max": v["solve_s_max"]}
                      for k, v in best["models"].items()},
            "items_per_guide": best["items_per_guide"],
            "solve_s": best["solve_s"]}
    return out
