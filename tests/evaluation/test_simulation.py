"""Simulated tours: group invariant, coverage range, curves, KB knowledge = what was heard."""
from __future__ import annotations

import pytest

from mrtm.evaluation import experiment_names, SimConfig, generate_set, simulate
from mrtm.evaluation.experiments import _area, curve_of
from mrtm.evaluation.simulation import _Tour


def _watch_groups(monkeypatch):
    """Check the one-group-each invariant before and after every exchange."""
    seen = []
    original = _Tour.exchange

    def exchange(self, a, b, t):
        self.check_groups()
        moved = original(self, a, b, t)
        self.check_groups()
        seen.append(moved)
        return moved
    monkeypatch.setattr(_Tour, "exchange", exchange)
    return seen


@pytest.mark.parametrize("strategy", experiment_names())
def test_invariants_of_every_strategy(strategy, small_set, monkeypatch):
    seen = _watch_groups(monkeypatch)
    result = simulate(small_set, SimConfig(strategy=strategy))
    members = sorted(p for group in result.groups.values() for p in group)
    assert members == sorted(small_set.participants)
    assert 0.0 <= result.pooled_coverage <= 1.0
    assert all(0.0 <= result.coverage(p) <= 1.0 for p in small_set.participants)
    curve = curve_of(result)
    assert len(curve) >= 11 and curve[0] == 0.0
    assert all(a <= b for a, b in zip(curve, curve[1:]))
    assert curve[-1] == pytest.approx(result.pooled_coverage)
    if strategy in ("random", "ordered"):
        assert not seen and not result.transfers
    elif strategy == "interests":
        assert len(seen) == 1 and all(t == 0.0 for t, *_ in result.transfers)
    for t, pid, src, dst in result.transfers:
        assert src != dst and pid in small_set.participants


def test_random_and_ordered_tell_the_same_but_ordered_earlier():
    for seed in range(3):
        test = generate_set(seed=seed)
        r = simulate(test, SimConfig("random", knowledge="ledger"))
        o = simulate(test, SimConfig("ordered", knowledge="ledger"))
        assert o.pooled_coverage == pytest.approx(r.pooled_coverage)
        assert _area(curve_of(o)) >= _area(curve_of(r))


def test_kb_knowledge_equals_what_was_heard(small_set):
    result = simulate(small_set, SimConfig("others_knowledge"))
    assert result.kbs and result.exchanges >= 1
    for robot, group in result.groups.items():
        kb = result.kbs[robot]
        for pid in group:
            assert kb.knowledge(pid) == frozenset(result.heard[pid]), pid


def test_planning_from_kb_or_ledger_gives_the_same_tour(small_set):
    for strategy in ("ordered", "own_knowledge", "others_knowledge"):
        a = simulate(small_set, SimConfig(strategy))
        b = simulate(small_set, SimConfig(strategy, knowledge="ledger"))
        assert a.heard == b.heard and a.transfers == b.transfers, strategy
        assert a.provided == b.provided


def test_transfer_cost_never_adds_transfers(small_set, monkeypatch):
    from mrtm.collab import matching
    free = simulate(small_set, SimConfig("own_knowledge", knowledge="ledger"))
    choose, moved = matching.choose_transfers, []

    def spy(strategy, owner, peer, contents, **kw):
        ids = choose(strategy, owner, peer, contents, **kw)
        for p in owner.group:
            if p.id in ids:
                moved.append(matching.benefit(strategy, p, owner, contents))
        return ids

    monkeypatch.setattr(matching, "choose_transfers", spy)
    dear = simulate(small_set, SimConfig("own_knowledge", knowledge="ledger",
                                         transfer_cost=1e9))
    # at any cost a participant whose guide has nothing left for it still moves
    assert 0 < len(dear.transfers) < len(free.transfers)
    assert moved == [0.0] * len(dear.transfers)


def test_more_robots_keep_the_invariant(monkeypatch):
    from mrtm.evaluation import SetConfig
    test = generate_set(SetConfig(robots=4, participants_per_robot=3, floors=3,
                                  offices_per_floor=6), seed=4)
    _watch_groups(monkeypatch)
    result = simulate(test, SimConfig("others_knowledge", knowledge="ledger"))
    assert sorted(p for g in result.groups.values() for p in g) == sorted(test.participants)


def test_bad_config_is_refused():
    with pytest.raises(ValueError):
        SimConfig(strategy="telepathy")
    with pytest.raises(ValueError):
        SimConfig(exchange="sometimes")


def test_with_more_robots_a_tour_record_reaches_each_robot_once():
    from mrtm.evaluation import SetConfig
    test = generate_set(SetConfig(robots=4, participants_per_robot=3, floors=3,
                                  offices_per_floor=8), seed=2)
    kb = simulate(test, SimConfig("own_knowledge"))
    ledger = simulate(test, SimConfig("own_knowledge", knowledge="ledger"))
    assert kb.heard == ledger.heard and kb.transfers == ledger.transfers
    told = len(kb.provided)
    assert told and told * 2 <= kb.tours_shipped <= told * 3        # R - 1 = 3 at most
    for robot, group in kb.groups.items():
        for pid in group:
            assert kb.kbs[robot].knowledge(pid) == frozenset(kb.heard[pid])
