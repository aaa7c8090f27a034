"""``mrtm-eval``: the evaluation of paper §6.2 (Fig. 9, Fig. 10, Table 1) and beyond.

``mrtm-eval --sets N --robots R --participants P --seed S --out DIR`` writes
``DIR/results.json`` (docs/results.md), ``DIR/fig9.png``, ``DIR/fig10.png`` and
``DIR/table1.json`` (also printed); ``--knowledge ledger`` plans from the simulation's
ledger instead of the robots' knowledge bases (same results). ``--seeds K`` repeats the
evaluation on K disjoint blocks of N sets (``mrtm.evaluation.seeds``): results.json's
``strategies`` and the figures average all K x N sets, its ``seeds`` gives each strategy's
spread over the seeds and how often each of the paper's relations holds. ``--beyond`` adds
``DIR/beyond.json``, ``DIR/fig_tradeoff.png`` and ``DIR/fig_fairness.png``;
results.json's ``bound`` is the best coverage any strategy could reach on each set
(``mrtm.evaluation.bound``) and each strategy's share of it; the figures draw it.
``--window MIN`` (repeatable) adds ``DIR/window.json``: every strategy and the bound with
no stop started after MIN minutes (``mrtm.evaluation.window``).
``--differences`` adds ``DIR/differences.json`` (``mrtm.evaluation.differences``);
``--bids`` adds ``DIR/bids.json``: a day at the desk, first-free against bids, over
``--sets`` x ``--seeds`` days, and the exchange with and without languages on as many
sets (``mrtm.evaluation.day``).
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

from mrtm.evaluation import (beyond, bound, day, differences, figures, seeds, table1,
                             window)
from mrtm.evaluation.experiments import aggregate, run_experiments
from mrtm.evaluation.generator import SetConfig
from mrtm.evaluation.simulation import experiment_names, SimConfig

log = logging.getLogger(__name__)

PAPER = {"coverage_best": 0.90, "interests_over_ordered": 0.10,
         "own_knowledge_over_interests": 0.08, "others_knowledge_over_interests": 0.09}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mrtm-eval", description=__doc__.splitlines()[0])
    p.add_argument("--sets", type=int, default=10, help="test sets (default 10)")
    p.add_argument("--robots", type=int, default=2, help="robots (default 2)")
    p.add_argument("--participants", type=int, default=5,
                   help="participants per robot (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first set (default 0)")
    p.add_argument("--seeds", type=int, default=1,
                   help="evaluations of --sets sets each, on disjoint sets (default 1)")
    p.add_argument("--out", type=Path, default=Path("results/eval"), help="output folder")
    p.add_argument("--offices", type=int, default=SetConfig.offices_per_floor,
                   help="offices per floor (default %(default)s)")
    p.add_argument("--floors", type=int, default=9, help="floors (default 9)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="worker processes (default: min(2, cpus))")
    p.add_argument("--transfer-cost", type=float, default=0.0,
                   help="transfer cost of the exchange strategies (default 0)")
    p.add_argument("--knowledge", choices=("kb", "ledger"), default="kb",
                   help="what plans read knowledge from: each robot's knowledge base, fed by "
                        "its tours and the deltas it receives (kb, default), or the "
                        "simulation's ledger of what was heard (ledger: no knowledge bases, "
                        "same results, faster)")
    p.add_argument("--no-table1", action="store_true", help="skip Table 1")
    p.add_argument("--table1-from", type=Path, metavar="BENCH_JSON",
                   help="take Table 1 from a results/bench.json (make bench measures it) "
                        "instead of measuring it again")
    p.add_argument("--beyond", action="store_true",
                   help="also more robots, larger groups, transfer cost, fairness")
    p.add_argument("--beyond-sets", type=int, default=3,
                   help="test sets of each beyond-the-paper setting (default 3)")
    p.add_argument("--differences", action="store_true",
                   help="also measure each of the simulation's differences from the paper "
                        "against the alternative, on every set of every seed")
    p.add_argument("--bids", action="store_true",
                   help="also a day at the desk: groups with languages and interests booked "
                        "first-free or by the guides' quotes, one day a set")
    p.add_argument("--window", type=float, action="append", default=[], metavar="MINUTES",
                   help="also every strategy and the bound with no stop started after "
                        "MINUTES (repeatable), on every set: window.json")
    p.add_argument("-v", "--verbose", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        config = SetConfig(robots=args.robots, participants_per_robot=args.participants,
                           floors=args.floors, offices_per_floor=args.offices)
    except ValueError as exc:
        print(f"mrtm-eval: {exc}", file=sys.stderr)
        return 2
    if args.sets < 1 or args.seeds < 1:
        print("mrtm-eval: --sets and --seeds must be at least 1", file=sys.stderr)
        return 2
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    sims = {name: SimConfig(strategy=name, transfer_cost=args.transfer_cost,
                            knowledge=args.knowledge) for name in experiment_names()}
    runs = run_experiments(config, args.sets * args.seeds, args.seed, sims, args.jobs)
    strategies = {name: aggregate(rows) for name, rows in runs.items()}
    spread = seeds.summarize(runs, args.sets, args.seed)
    eval_s = time.perf_counter() - started
    best = bound.evaluate(config, runs, args.sets, args.jobs)
    best["detail_rule"] = window.detail_rule(config, args.sets * args.seeds, args.seed,
                                             "others_knowledge", runs["others_knowledge"],
                                             args.jobs)
    targets = seeds.targets(strategies)
    targets["others_knowledge_points_below_best"] = \
        best["strategies"]["others_knowledge"]["points_below_best"]
    targets["others_knowledge_within_5_of_best"] = \
        targets["others_knowledge_points_below_best"] <= 5.0
    results = {
        "config": {"sets": args.sets, "robots": args.robots,
                   "participants_per_robot": args.participants, "floors": args.floors,
                   "seed": args.seed, "seeds": args.seeds, "generator": config.to_dict(),
                   "simulation": {k: v for k, v in vars(sims[experiment_names()[0]]).items()
                                  if k != "strategy" and v is not None},
                   "jobs": args.jobs},
        "strategies": strategies,
        "targets": targets,
        "seeds": spread,
        "bound": best,
        "paper": PAPER,
        "timing": {"evaluation_s": round(eval_s, 2),
                   "cpus": os.cpu_count(), "python": platform.python_version()},
    }
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    lines = {m: best["models"][m]["coverage"] for m in bound.MODELS}
    figures.fig9(strategies, out / "fig9.png", lines)
    figures.fig10(strategies, out / "fig10.png", lines)
    for name in experiment_names():
        s = strategies[name]
        print(f"{name:19s} coverage {100 * s['coverage']:5.1f}% (strict "
              f"{100 * s['coverage_strict']:5.1f}%)  transfers/participant "
              f"{s['transfers_per_participant']:.2f}  curve area {s['curve_area']:.3f}  "
              f"of the best possible {100 * best['strategies'][name]['share_of_best']:5.1f}%")
    exact = min(best["models"][m]["exact_sets"] for m in bound.MODELS)
    print("best possible: " + ", ".join(f"{m} {100 * lines[m]:.1f}%" for m in bound.MODELS)
          + f" ({best['solver']}; exact on {exact} of {args.sets * args.seeds} sets, "
          f"{best['solve_s']} s)")
    rule = best["detail_rule"]
    print(f"others' knowledge with every detail told: {100 * rule['coverage_all_details']:.1f}% "
          f"(with the rule {100 * rule['coverage']:.1f}%), tours "
          f"{rule['tour_length_all_details_s']:.0f} s (with the rule {rule['tour_length_s']:.0f} s)")
    if args.window:
        started = time.perf_counter()
        study = window.windows(config, args.sets * args.seeds, args.seed, args.window,
                               args.jobs)
        study_s = round(time.perf_counter() - started, 1)
        (out / "window.json").write_text(json.dumps({"windows": study, "measure_s": study_s,
                                                     "sets": args.sets * args.seeds,
                                                     "seed": args.seed},
                                                    indent=2) + "\n")
        for m, w in study.items():
            print(f"{m} min window: best possible {100 * w['bound']['moves']['coverage']:.1f}%; "
                  + ", ".join(f"{n} {100 * s['coverage']:.1f}%"
                              for n, s in w["strategies"].items()))
        print(f"windows in {study_s} s")
    if args.seeds > 1:
        print(seeds.format_table(spread, figures.label))
    print(f"evaluation: {args.seeds} x {args.sets} sets x {len(experiment_names())} strategies "
          f"in {eval_s:.1f} s")
    if args.differences:
        started = time.perf_counter()
        diff = differences.measure(config, args.sets * args.seeds, args.seed, args.jobs)
        diff["measure_s"] = round(time.perf_counter() - started, 1)
        (out / "differences.json").write_text(json.dumps(diff, indent=2) + "\n")
        print(differences.format_table(diff))
        print(f"differences in {diff['measure_s']} s")
    if args.bids:
        days = day.run_days(day.DayConfig(floors=args.floors, offices_per_floor=args.offices),
                            args.sets * args.seeds, args.seed)
        days["exchange"] = day.exchange_languages(args.sets * args.seeds, args.seed, config)
        (out / "bids.json").write_text(json.dumps(days, indent=2) + "\n")
        print(day.format_table(days))
        print(f"bids: {args.sets * args.seeds} days in {days['measure_s']} s")
    if not args.no_table1:
        t1 = _table1(args)
        (out / "table1.json").write_text(json.dumps(t1, indent=2) + "\n")
        print(table1.format_table(t1))
    if args.beyond:     # on the first seed's sets, and compared with that seed's figures
        _beyond(config, args, {name: aggregate(rows[:args.sets])
                               for name, rows in runs.items()}, out)
    return 0


def _table1(args) -> dict:
    if args.table1_from is not None:
        try:
            t1 = json.loads(args.table1_from.read_text())["table1"]
        except (OSError, ValueError, KeyError) as e:
            raise SystemExit(f"mrtm-eval: --table1-from {args.table1_from}: no Table 1 there "
                             f"({type(e).__name__}: {e}); run make bench first")
        return dict(t1, source=str(args.table1_from))
    start = time.perf_counter()
    t1 = table1.measure(args.sets, args.seed)
    t1["measure_s"] = round(time.perf_counter() - start, 2)
    return t1


def _beyond(config: SetConfig, args, strategies: dict, out: Path) -> None:
    start = time.perf_counter()
    base = replace(config, robots=2, participants_per_robot=5)
    points = beyond.tradeoff(base, args.sets, args.seed, args.jobs)
    best_name = max(strategies, key=lambda k: strategies[k]["coverage"])
    best = dict(strategies[best_name], strategy=best_name)
    best.pop("curve", None)
    pick = beyond.pick_tradeoff(best, points)
    grown = beyond.scale(base, args.beyond_sets, args.seed, args.jobs)
    data = {"tradeoff": points, "tradeoff_pick": pick, "scale": grown,
            "beyond_s": round(time.perf_counter() - start, 1),
            "note": "knowledge read from the simulation ledger (equal to the KBs', tested)"}
    (out / "beyond.json").write_text(json.dumps(data, indent=2) + "\n")
    figures.tradeoff_figure(points, out / "fig_tradeoff.png")
    figures.fairness_figure(grown["robots"], out / "fig_fairness.png")
    print(f"trade-off: {'found' if pick['found'] else 'NOT found'}: {pick['strategy']} at "
          f"cost {pick['transfer_cost']:g}: coverage {100 * pick['coverage']:.1f}% "
          f"(best {100 * pick['best_coverage']:.1f}%), transfers/participant "
          f"{pick['transfers_per_participant']:.2f} (best "
          f"{pick['best_transfers_per_participant']:.2f})")
    print(f"beyond the paper in {data['beyond_s']} s")


if __name__ == "__main__":
    sys.exit(main())
