"""The best coverage any strategy could reach on a test set, solved by an integer program.

Three models, each an upper bound on the pooled coverage (``TourResult.pooled``) of the
tours it admits, solved with PuLP's bundled CBC:

``moves``
    participants may be with any guide at any moment (a move costs nothing and needs no
    encounter): the bound on every strategy;
``fixed``
    each participant stays with one guide, chosen freely before the tour: the bound on a
    one-off exchange at the start (``interests``);
``given``
    each participant stays in the generator's group: the bound on ``ordered`` and
    ``random``.

A guide tells only content on its topics; a participant hears an item if a guide they
are with tells it. Without a tour window (``window_s=None``, the paper's setting) a guide
can tell everything it knows, so ``moves`` is every relevant item (100%) and ``fixed``
and ``given`` are each participant's best guide. With a window, at most
``floor(window_s / item_s) + s`` items are told by a guide, and heard by a participant
(one guide at a time), where ``s`` is the most items one office holds: a stop may start
until the window closes and then tells its items to the end. Travel, the order of the
stops and the timing of the moves are left out (they only take away), so the bound is
admissible, not reachable. When CBC does not prove its optimum within ``time_limit_s``,
the bound is the model's LP relaxation (``exact=False``), still an upper bound.
"""
from __future__ import annotations

import math
import statistics
import time
import warnings
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import pulp

from mrtm.evaluation.generator import SetConfig, TestSet, generate_set

__all__ = ["MODELS", "BOUNDS_OF", "Bound", "coverage_bound", "bounds", "cbc", "evaluate"]

MODELS = ("moves", "fixed", "given")

#: Which model bounds which experiment (the tightest that admits its tours).
BOUNDS_OF = {"random": "given", "ordered": "given", "interests": "fixed"}


@dataclass(frozen=True)
class Bound:
    """One model's bound on one set: pooled coverage, and how it was obtained."""
    model: str
    coverage: float
    exact: bool           # CBC proved the integer optimum (else: the LP relaxation)
    solve_s: float
    items_per_guide: int | None      # the window's budget (None: no window)


def cbc(time_limit_s: float | None = None):
    """The CBC that PuLP bundles. PuLP 3.3 calls it deprecated in favour of COIN_CMD over
    the ``cbcbox`` package, a 200 MB wheel; the bundled one is the same solver."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return pulp.PULP_CBC_CMD(msg=False, timeLimit=time_limit_s)


def _budget(test: TestSet, window_s: float | None, item_s: float) -> int | None:
    if window_s is None:
        return None
    if window_s < 0 or item_s <= 0:
        raise ValueError("window_s must be >= 0 and item_s > 0")
    per_office = Counter(c.location for c in test.contents.values())
    return math.floor(window_s / item_s) + max(per_office.values(), default=0)


def coverage_bound(test: TestSet, model: str = "moves", window_s: float | None = None,
                   item_s: float = 30.0, time_limit_s: float = 60.0) -> Bound:
    """The ``model``'s best pooled coverage of ``test`` (see the module)."""
    if model not in MODELS:
        raise ValueError(f"unknown model {model!r}; one of {MODELS}")
    budget = _budget(test, window_s, item_s)
    started = time.perf_counter()
    relevant = {p: test.relevant(p) for p in test.participants}
    total = sum(len(r) for r in relevant.values())
    if total == 0:
        return Bound(model, 1.0, True, 0.0, budget)
    value, exact = _solve(model, test, relevant, budget, time_limit_s, relax=False)
    if not exact:
        value, _ = _solve(model, test, relevant, budget, time_limit_s, relax=True)
    return Bound(model, min(1.0, value / total), exact, time.perf_counter() - started, budget)


def _classes(test: TestSet, relevant: dict, model: str):
    """Participants with the same relevant items (and, for ``given``, the same group) are
    one type; items wanted by the same types and known by the same guides are one class.
    Within a type or a class any one is as good as another, so the model counts them."""
    group = {p: r.id for r in test.robots for p in r.participants}
    types: dict[tuple, list[str]] = {}
    for p in sorted(relevant):
        key = (relevant[p], group.get(p) if model == "given" else None)
        types.setdefault(key, []).append(p)
    type_list = list(types.values())
    knows = {r.id: frozenset(r.topics) for r in test.robots}
    classes: dict[tuple, int] = Counter()
    for c, item in test.contents.items():
        wanted = frozenset(k for k, members in enumerate(type_list)
                           if c in relevant[members[0]])
        if wanted:
            by = frozenset(r for r, topics in knows.items() if item.topic in topics)
            classes[wanted, by] += 1
    return type_list, [group.get(members[0]) for members in type_list], classes


def _solve(model, test, relevant, budget, time_limit_s, relax):
    types, given, classes = _classes(test, relevant, model)
    integer = pulp.LpContinuous if relax else pulp.LpInteger
    binary = pulp.LpContinuous if relax else pulp.LpBinary
    prob = pulp.LpProblem("coverage_bound", pulp.LpMaximize)
    guides = sorted(r.id for r in test.robots)
    cls = list(classes)
    # tell[r, c]: how many items of class c guide r tells
    tell = {(r, c): prob.add_variable(f"t_{g}_{c}", 0, classes[key], integer)
            for g, r in enumerate(guides) for c, key in enumerate(cls) if r in key[1]}
    for g in guides:
        if budget is not None:
            prob += pulp.lpSum(v for (r, _), v in tell.items() if r == g) <= budget
    heard = []
    if model == "moves":
        # one member of type t hears hear[t, c] of the class's items told by anyone
        for t, members in enumerate(types):
            mine = []
            for c, (wanted, by) in enumerate(cls):
                if t in wanted and by:
                    h = prob.add_variable(f"h_{t}_{c}", 0, classes[wanted, by])
                    prob += h <= pulp.lpSum(tell[r, c] for r in by)
                    mine.append(h)
            if budget is not None:
                prob += pulp.lpSum(mine) <= budget
            heard += [len(members) * h for h in mine]
    else:
        for t, members in enumerate(types):
            n = len(members)
            placed = []                       # m * b over the guides: the type's members
            for g, r in enumerate(guides):
                if model == "given":          # m members of the type with r: known
                    sizes = {n if given[t] == r else 0: 1}
                else:                         # one-hot over m = 0..n
                    sizes = {m: prob.add_variable(f"b_{t}_{g}_{m}", 0, 1, binary)
                             for m in range(n + 1)}
                    prob += pulp.lpSum(sizes.values()) == 1
                    placed += [m * b for m, b in sizes.items()]
                for c, (wanted, by) in enumerate(cls):
                    if t not in wanted or r not in by:
                        continue
                    for m, b in sizes.items():
                        if m == 0:
                            continue
                        # w = b * tell[r, c]: what the m members with r hear of class c
                        w = prob.add_variable(f"w_{t}_{g}_{c}_{m}", 0, classes[wanted, by])
                        prob += w <= tell[r, c]
                        prob += w <= classes[wanted, by] * b
                        heard.append(m * w)
            if model == "fixed":
                prob += pulp.lpSum(placed) == n
    prob += pulp.lpSum(heard)
    status = prob.solve(cbc(time_limit_s))
    optimal = pulp.LpStatus[status] == "Optimal" and prob.sol_status == pulp.LpSolutionOptimal
    if relax and not optimal:
        raise RuntimeError(f"the LP relaxation of the {model!r} bound did not solve: "
                           f"{pulp.LpStatus[status]}")
    return pulp.value(prob.objective) or 0.0, optimal


def bounds(test: TestSet, window_s: float | None = None, item_s: float = 30.0,
           time_limit_s: float = 60.0) -> dict[str, Bound]:
    """Every model's bound on ``test``."""
    return {m: coverage_bound(test, m, window_s, item_s, time_limit_s) for m in MODELS}


def _set_bounds(args: tuple) -> tuple[int, dict[str, Bound]]:
    config, seed, window_s, time_limit_s = args
    return seed, bounds(generate_set(config, seed), window_s, time_limit_s=time_limit_s)


def evaluate(config: SetConfig, runs: dict[str, list], sets: int, jobs: int = 1,
             window_s: float | None = None, time_limit_s: float = 60.0) -> dict:
    """results.json's ``bound``: every model's bound on each set the runs were made on,
    and each strategy's coverage as a share of it, overall and per seed of ``sets`` sets.

    ``runs`` maps an experiment to its RunSummary list (mrtm.evaluation.experiments)."""
    started = time.perf_counter()
    order = sorted({r.seed for rows in runs.values() for r in rows})
    work = [(config, s, window_s, time_limit_s) for s in order]
    if jobs > 1 and len(work) > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            solved = dict(pool.map(_set_bounds, work, chunksize=1))
    else:
        solved = dict(map(_set_bounds, work))
    models = {}
    for m in MODELS:
        got = [solved[s][m] for s in order]
        models[m] = {"coverage": round(statistics.fmean(b.coverage for b in got), 4),
                     "coverage_per_set": [round(b.coverage, 4) for b in got],
                     "exact_sets": sum(b.exact for b in got),
                     "solve_s_mean": round(statistics.fmean(b.solve_s for b in got), 3),
                     "solve_s_max": round(max(b.solve_s for b in got), 3)}
    blocks = [order[i:i + sets] for i in range(0, len(order), sets)]

    def share(rows, model, seeds) -> float:
        cov = {r.seed: r.coverage for r in rows}
        best = statistics.fmean(solved[s][model].coverage for s in seeds)
        return round(statistics.fmean(cov[s] for s in seeds) / best, 4) if best else 1.0

    strategies = {}
    for name, rows in runs.items():
        own = BOUNDS_OF.get(name, "moves")
        cov = statistics.fmean(r.coverage for r in rows)
        strategies[name] = {
            "share_of_best": share(rows, "moves", order),
            "points_below_best": round(100 * (models["moves"]["coverage"] - cov), 2),
            "own_bound": own,
            "share_of_own_bound": share(rows, own, order),
            "share_of_best_per_seed": [share(rows, "moves", b) for b in blocks]}
    if window_s is None:
        window = {"window_s": None, "window_s_why": "no tour window (the paper's): each "
                  "guide may tell all it knows"}
    else:        # [min, max] over the sets: it counts the fullest office of each
        budgets = [solved[s]["moves"].items_per_guide for s in order]
        window = {"window_s": window_s, "items_per_guide": [min(budgets), max(budgets)]}
    return {**window, "models": models, "strategies": strategies,
            "solve_s": round(time.perf_counter() - started, 2),
            "solver": f"CBC bundled with PuLP {pulp.__version__}",
            "time_limit_s": time_limit_s}
