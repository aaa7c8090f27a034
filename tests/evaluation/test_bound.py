"""The coverage bound: the counted model equals an item-by-item one, and no tour beats it."""
from __future__ import annotations

from collections import Counter

import pulp
import pytest

from mrtm.evaluation import SetConfig, SimConfig, experiment_names, generate_set, simulate
from mrtm.evaluation.bound import BOUNDS_OF, MODELS, cbc, coverage_bound

TINY = SetConfig(floors=2, offices_per_floor=4, participants_per_robot=3, prior_knowledge=0.3)


def _item_by_item(test, model, window_s, item_s=30.0):
    """The same bound written per participant and per item, without the counting."""
    people = sorted(test.participants)
    relevant = {p: test.relevant(p) for p in people}
    guides = [r.id for r in test.robots]
    knows = {r.id: {c for c, i in test.contents.items() if i.topic in r.topics}
             for r in test.robots}
    group = {p: r.id for r in test.robots for p in r.participants}
    prob = pulp.LpProblem("oracle", pulp.LpMaximize)
    tell = {(r, c): prob.add_variable(f"t_{r}_{c}".replace("-", "_"), 0, 1, pulp.LpBinary)
            for r in guides for c in knows[r]}
    with_ = {(p, r): prob.add_variable(f"m_{p}_{r}", 0, 1, pulp.LpBinary)
             for p in people for r in guides}
    if window_s is not None:
        per_office = max(Counter(i.location for i in test.contents.values()).values())
        budget = int(window_s // item_s) + per_office
        for r in guides:
            prob += pulp.lpSum(v for (g, _), v in tell.items() if g == r) <= budget
    hear = {}
    for p in people:
        if model != "moves":
            prob += pulp.lpSum(with_[p, r] for r in guides) == 1
            if model == "given":
                prob += with_[p, group[p]] == 1
        for c in relevant[p]:
            h = hear[p, c] = prob.add_variable(f"h_{p}_{c}".replace("-", "_"), 0, 1)
            if model == "moves":
                prob += h <= pulp.lpSum(tell[r, c] for r in guides if (r, c) in tell)
            else:
                parts = []
                for r in guides:
                    if (r, c) in tell:
                        z = prob.add_variable(f"z_{p}_{r}_{c}".replace("-", "_"), 0, 1)
                        prob += z <= tell[r, c]
                        prob += z <= with_[p, r]
                        parts.append(z)
                prob += h <= pulp.lpSum(parts)
        if window_s is not None and model == "moves":
            prob += pulp.lpSum(hear[p, c] for c in relevant[p]) <= budget
    prob += pulp.lpSum(hear.values())
    assert pulp.LpStatus[prob.solve(cbc())] == "Optimal"
    return pulp.value(prob.objective) / sum(len(r) for r in relevant.values())


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("window_s", [None, 60.0, 150.0, 400.0])
def test_the_counted_model_is_the_item_by_item_one(seed, window_s):
    test = generate_set(TINY, seed=seed)
    for model in MODELS:
        bound = coverage_bound(test, model, window_s)
        assert bound.exact
        assert bound.coverage == pytest.approx(_item_by_item(test, model, window_s),
                                               abs=1e-9), model


@pytest.mark.parametrize("window_s", [None, 900.0])
@pytest.mark.parametrize("robots", [2, 3])
def test_no_simulated_tour_covers_more_than_its_bound(window_s, robots):
    config = SetConfig(robots=robots, floors=3, offices_per_floor=8, prior_knowledge=0.2)
    for seed in range(3):
        test = generate_set(config, seed=seed)
        bound = {m: coverage_bound(test, m, window_s).coverage for m in MODELS}
        assert bound["given"] <= bound["fixed"] + 1e-9 <= bound["moves"] + 2e-9
        for name in experiment_names():
            got = simulate(test, SimConfig(strategy=name, knowledge="ledger",
                                           max_time_s=window_s)).pooled_coverage
            tightest = bound[BOUNDS_OF.get(name, "moves")]
            assert got <= tightest + 1e-9, (seed, name, got, tightest)


def test_without_a_window_moves_reach_every_relevant_item_and_a_group_its_best_guide():
    test = generate_set(TINY, seed=5)
    assert coverage_bound(test, "moves").coverage == 1.0
    knows = {r.id: r.topics for r in test.robots}
    best = sum(max(sum(test.contents[c].topic in topics for c in test.relevant(p))
                   for topics in knows.values()) for p in test.participants)
    total = sum(len(test.relevant(p)) for p in test.participants)
    assert coverage_bound(test, "fixed").coverage == pytest.approx(best / total)


def test_a_longer_window_never_lowers_the_bound_and_a_zero_window_is_one_stop():
    test = generate_set(TINY, seed=1)
    for model in MODELS:
        values = [coverage_bound(test, model, w).coverage for w in (0.0, 60.0, 300.0, None)]
        assert values == sorted(values), (model, values)
    assert coverage_bound(test, "moves", 0.0).items_per_guide >= 1


def test_a_wrong_model_or_window_is_refused_by_name():
    test = generate_set(TINY, seed=0)
    with pytest.raises(ValueError, match="unknown model 'best'"):
        coverage_bound(test, "best")
    with pytest.raises(ValueError, match="window_s"):
        coverage_bound(test, "moves", -1.0)
