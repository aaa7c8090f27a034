"""Where the simulation differs from the paper, each choice measured against the other
on the same test sets: ``mrtm-eval --differences`` writes ``DIR/differences.json``.

Each row names a choice, what the paper says and what we do, and gives, for the strategies
it concerns, coverage (the paper's metric), strict coverage, transfers per participant and
the tour's length under ours and under each alternative, over every set of every seed.
Plans read knowledge from the simulation's ledger (equal to the knowledge bases', tested).
"""
from __future__ import annotations

import logging
import statistics
from dataclasses import dataclass, replace
from typing import Callable

from mrtm.evaluation.experiments import RunSummary, run_experiments
from mrtm.evaluation.generator import SetConfig
from mrtm.evaluation.simulation import experiment_names, SimConfig

log = logging.getLogger(__name__)

__all__ = ["MORE_THAN_HALF", "Difference", "DIFFERENCES", "measure", "format_table"]

#: A detail threshold that tells details only when more than half of the group wants them
#: (the planner tells them when the keen are at least threshold x group size; this one is
#: above half by less than one member in any group under a million).
MORE_THAN_HALF = 0.5000001

_FIVE = ("random", "ordered", "interests", "own_knowledge", "others_knowledge")
_EXCHANGE = ("interests", "own_knowledge", "others_knowledge")
_FLOOR = ("own_knowledge", "others_knowledge")

#: An alternative: (strategy, set config, sim config) -> the same under the alternative.
Change = Callable[[str, SetConfig, SimConfig], tuple[SetConfig, SimConfig]]


def _sim(**changes) -> Change:
    return lambda name, cfg, sim: (cfg, replace(sim, **changes))


def _set(**changes) -> Change:
    return lambda name, cfg, sim: (replace(cfg, **changes), sim)


def _strategy(to: str) -> Change:
    return lambda name, cfg, sim: (cfg, replace(sim, strategy=to))


@dataclass(frozen=True)
class Difference:
    name: str
    paper: str
    ours: str
    strategies: tuple[str, ...]
    alternatives: dict[str, Change]


def _path_rule_default() -> bool:
    return SimConfig().path_rule


DIFFERENCES = (
    Difference("own_knowledge_rule",
               "own knowledge removes from the matching topics the content the robots "
               "already covered and what the participant knows (§5.3.3)",
               "own knowledge counts the items on the shared topics the participant has not "
               "heard: our planner tells an item again to anyone who has not heard it",
               ("own_knowledge",), {"paper's rule (own_knowledge_paper)":
                                    _strategy("own_knowledge_paper")}),
    Difference("keep_one",
               "not said (a taker takes every better-matching participant, §5.3.2)",
               "the simulation may give a guide's whole group away; the live guides keep "
               "one participant each (an empty guide would stop touring)",
               _EXCHANGE, {"keep one, as the live guides": _sim(keep_one=True)}),
    Difference("idle_robots_travel",
               "not said",
               "a robot with nothing left to tell goes to the floor of the nearest robot "
               "still touring, so that they meet and exchange",
               _FLOOR, {"idle robots stay where they are": _sim(wander=False)}),
    Difference("path_rule",
               "robots with the lower id keep their path, the others recalculate their "
               "next point (§5.4)",
               "applied as the live guides apply it: off a lower id's next stop"
               if _path_rule_default() else "not applied in the simulation",
               _FIVE, {("not applied" if _path_rule_default() else "applied"):
                       _sim(path_rule=not _path_rule_default())}),
    Difference("details_threshold",
               "details when more than 50% of the group is interested (text); P >= 50% "
               "(Eq. 1)",
               "details when at least half of the group is interested (Eq. 1)",
               _FIVE, {"more than half": _sim(detail_threshold=MORE_THAN_HALF)}),
    Difference("participant_interests",
               "interests selected randomly out of a predefined list of topics (how many "
               "not said)",
               "two of the four topics each",
               _FIVE, {"one of four": _set(participant_interests=1),
                       "three of four": _set(participant_interests=3)}),
    Difference("exchange_per_encounter",
               "robots exchange context each time they are on the same floor (§5.3)",
               "once per encounter: a pair exchanges again only after one of them changed "
               "floor (the live guides exchange on every beat they share a floor)",
               _FLOOR, {"at every stop on a shared floor": _sim(exchange="every_stop")}),
    Difference("robot_topics",
               "not said (the example's robots know overlapping topic lists)",
               "each generated robot knows 3 of the 4 topics",
               _FIVE, {"2 of 4": _set(robot_interests=2), "4 of 4": _set(robot_interests=4)}),
    Difference("offices_per_floor",
               "not said (Table 1's building has 1,453 individuals)",
               "32 offices a floor in the evaluation (Table 1 is measured on 63, the "
               "paper's size)",
               _FIVE, {"63 offices a floor": _set(offices_per_floor=63)}),
    Difference("prior_knowledge",
               "participants may know content before the tour (planner step 2)",
               "generated participants know nothing before the tour",
               _FIVE, {"a quarter of their items known": _set(prior_knowledge=0.25)}),
)


def _figures(rows: list[RunSummary]) -> dict:
    return {"coverage": round(statistics.fmean(r.coverage for r in rows), 4),
            "coverage_strict": round(statistics.fmean(r.coverage_strict for r in rows), 4),
            "transfers_per_participant": round(statistics.fmean(
                r.transfers / r.participants for r in rows), 4),
            "tour_length_s": round(statistics.fmean(r.end_time_s for r in rows), 1)}


def measure(config: SetConfig, sets: int, seed: int, jobs: int = 1,
            differences=DIFFERENCES) -> dict:
    """{"sets": n, "rows": [one per difference]} over ``sets`` sets from ``seed``."""
    base = {name: SimConfig(strategy=name, knowledge="ledger") for name in experiment_names()}
    ours = {name: _figures(rows) for name, rows in
            run_experiments(config, sets, seed, base, jobs).items()}
    rows = []
    for d in differences:
        row = {"name": d.name, "paper": d.paper, "ours": d.ours, "strategies": {}}
        for label, change in d.alternatives.items():
            by_config: dict[SetConfig, dict[str, SimConfig]] = {}
            for name in d.strategies:
                cfg, sim = change(name, config, base[name])
                by_config.setdefault(cfg, {})[name] = sim
            for cfg, sims in by_config.items():
                for name, runs in run_experiments(cfg, sets, seed, sims, jobs).items():
                    alt = _figures(runs)
                    entry = row["strategies"].setdefault(name, {"ours": ours[name]})
                    entry[label] = dict(alt, coverage_change=round(
                        alt["coverage"] - ours[name]["coverage"], 4))
        log.info("difference %s measured", d.name)
        rows.append(row)
    return {"sets": sets, "first_set_seed": seed, "knowledge": "ledger", "rows": rows}


def format_table(data: dict) -> str:
    """One line per (difference, alternative, strategy): ours, theirs, the change."""
    lines = [f"where the simulation differs from the paper ({data['sets']} sets): coverage "
             "ours -> alternative (points); tour length ours -> alternative"]
    for row in data["rows"]:
        for name, entry in row["strategies"].items():
            for label, alt in entry.items():
                if label == "ours":
                    continue
                lines.append(f"{row['name']:22s} {name:17s} {label:36s} "
                             f"{100 * entry['ours']['coverage']:5.1f}% -> "
                             f"{100 * alt['coverage']:5.1f}% "
                             f"({100 * alt['coverage_change']:+.1f}); "
                             f"{entry['ours']['tour_length_s'] / 60:5.1f} -> "
                             f"{alt['tour_length_s'] / 60:5.1f} min")
    return "\n".join(lines)
