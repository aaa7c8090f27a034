"""The paper's coverage and the strict one, on a hand-made set whose answer is known.

Two floors of two offices. cobot1 knows research, cobot2 history; nobody knows art.
  Office-1001: r1 (research introduction) with r2 (its details)
  Office-1002: h1 (history introduction)
  Office-2001: a1 (art introduction)
ann (cobot1's) wants research and art; bob (cobot2's) wants history and research.
Without exchange (``ordered``) cobot1 tells ann r1 r2, cobot2 tells bob h1.
"""
from __future__ import annotations

import pytest

from mrtm.evaluation import SetConfig, SimConfig, simulate
from mrtm.evaluation.experiments import aggregate, summarize
from mrtm.evaluation.generator import TestSet
from mrtm.semantic.concepts import DETAILS, INTRODUCTION, Content, Participant, Robot

TOPICS = ("art", "history", "research")


def _set(bob_knows=frozenset()) -> TestSet:
    contents = {
        "r1": Content("r1", "research", INTRODUCTION, "Office-1001", "r1", ("r2",)),
        "r2": Content("r2", "research", DETAILS, "Office-1001", "r2"),
        "h1": Content("h1", "history", INTRODUCTION, "Office-1002", "h1"),
        "a1": Content("a1", "art", INTRODUCTION, "Office-2001", "a1"),
    }
    people = {"ann": Participant("ann", frozenset({"research", "art"})),
              "bob": Participant("bob", frozenset({"history", "research"}), bob_knows)}
    robots = [Robot("cobot1", topics=frozenset({"research"}), location="Elevator-1",
                    participants=("ann",)),
              Robot("cobot2", topics=frozenset({"history"}), location="Elevator-1",
                    participants=("bob",))]
    cfg = SetConfig(floors=2, offices_per_floor=2, topics=TOPICS, robot_interests=1)
    return TestSet(cfg, 0, contents, robots, people)


def test_the_paper_metric_counts_what_some_robot_knows_the_strict_one_everything():
    test = _set()
    assert test.known_topics == {"research", "history"}
    # ann: art is known to no robot, so a1 is relevant only strictly
    assert test.relevant("ann") == {"r1", "r2"}
    assert test.relevant_strict("ann") == {"r1", "r2", "a1"}
    # bob: research counts though his own guide does not know it (cobot1 does)
    assert test.relevant("bob") == test.relevant_strict("bob") == {"r1", "r2", "h1"}
    result = simulate(test, SimConfig(strategy="ordered", knowledge="ledger"))
    assert result.heard == {"ann": {"r1", "r2"}, "bob": {"h1"}}
    assert result.coverage("ann") == 1.0 and result.coverage("ann", strict=True) == 2 / 3
    assert result.coverage("bob") == result.coverage("bob", strict=True) == 1 / 3
    # pooled over the participants: heard 3 of 5 relevant, 3 of 6 strictly
    assert result.pooled_coverage == pytest.approx(3 / 5)
    assert result.pooled(strict=True) == pytest.approx(3 / 6)
    run = summarize(result, seed=0, cost=0.0, wall_s=0.0)
    assert (run.coverage, run.coverage_strict) == (pytest.approx(0.6), pytest.approx(0.5))
    assert run.known_share == pytest.approx(5 / 6)
    entry = aggregate([run, run])
    assert (entry["coverage"], entry["coverage_strict"]) == (0.6, 0.5)
    # the curve's y is the paper's metric: it ends at the coverage
    assert entry["curve"][0] == [0.0, 0.0] and entry["curve"][-1] == [1.0, 0.6]


def test_what_a_participant_knew_before_the_tour_is_not_relevant():
    test = _set(bob_knows=frozenset({"r1"}))
    assert test.relevant("bob") == test.relevant_strict("bob") == {"r2", "h1"}
    result = simulate(test, SimConfig(strategy="ordered", knowledge="ledger"))
    # ann 2 of 2 (strict 2 of 3), bob 1 of 2
    assert result.pooled_coverage == pytest.approx(3 / 4)
    assert result.pooled(strict=True) == pytest.approx(3 / 5)


def test_an_exchange_that_brings_bob_to_research_raises_both_metrics_alike():
    # under others' knowledge cobot1 takes bob at the start (two items for him against
    # one), tells him r1 r2, then gives him back to cobot2 for h1
    result = simulate(_set(), SimConfig(strategy="others_knowledge", knowledge="ledger"))
    assert [(p, a, b) for _, p, a, b in result.transfers] == [("bob", "cobot2", "cobot1"),
                                                            ("bob", "cobot1", "cobot2")]
    assert result.heard["bob"] == {"h1", "r1", "r2"}
    assert result.pooled_coverage == pytest.approx(5 / 5)
    assert result.pooled(strict=True) == pytest.approx(5 / 6)
