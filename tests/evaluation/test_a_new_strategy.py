"""A matching strategy is one registered object: a fourth one, registered here in one
place, runs through matching, the guides' settings, the simulation and mrtm-eval."""
import json

import pytest

from mrtm.collab import GuideConfig
from mrtm.collab.matching import (STRATEGIES, GuideView, Strategy, choose_transfers,
                                  fixed_scorer, register, unregister)
from mrtm.evaluation import SetConfig, SimConfig, generate_set, simulate
from mrtm.evaluation.cli import main as mrtm_eval
from mrtm.evaluation.simulation import experiment_names
from mrtm.semantic.concepts import Content, Participant
from mrtm.tour import GuideSettings


def _cobot1_first(p, guide, model):
    """A toy strategy: every visitor would rather be with cobot1."""
    return 1.0 if guide.robot == "cobot1" else 0.0


@pytest.fixture
def first():
    register(Strategy("first", "Cobot1 first", fixed_scorer(_cobot1_first)))
    yield "first"
    unregister("first")


def test_a_registered_strategy_runs_everywhere(first, tmp_path):
    assert first in STRATEGIES and experiment_names()[-1] == first
    ann = Participant("ann", frozenset({"history"}))
    contents = {"c0": Content("c0", "history", "introduction", "o0")}
    owner = GuideView("cobot2", frozenset({"history"}), (ann, Participant("bob")))
    peer = GuideView("cobot1", frozenset({"art"}), ())
    assert choose_transfers(first, owner, peer, contents) == ["ann"]
    assert GuideConfig(strategy=first).strategy == first
    assert GuideSettings(strategy=first).strategy == first
    result = simulate(generate_set(SetConfig(robots=2, participants_per_robot=3), seed=1),
                      SimConfig(strategy=first, knowledge="ledger"))
    assert {(frm, to) for _, _, frm, to in result.transfers} == {("cobot2", "cobot1")}
    assert result.groups["cobot2"] == () and len(result.groups["cobot1"]) == 6
    out = tmp_path / "eval"
    assert mrtm_eval(["--sets", "1", "--out", str(out), "--knowledge", "ledger",
                      "--floors", "3", "--offices", "8", "--no-table1"]) == 0
    got = json.loads((out / "results.json").read_text())["strategies"]
    assert got[first]["transfers_per_participant"] > 0


def test_an_unknown_strategy_is_named_with_the_known_ones():
    from mrtm.core.errors import ConfigError
    with pytest.raises(ConfigError, match="unknown matching strategy 'nearest'.*interests"):
        GuideSettings(strategy="nearest")
    with pytest.raises(ValueError, match="unknown strategy 'nearest'"):
        SimConfig(strategy="nearest")
