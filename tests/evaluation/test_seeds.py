"""mrtm-eval over several seeds: each seed's figures, their spread and the paper's
relations counted on each; and the differences from the paper, measured."""
from __future__ import annotations

import json

import pytest

from mrtm.evaluation import seeds
from mrtm.evaluation.cli import main as mrtm_eval
from mrtm.evaluation.experiments import aggregate, run_experiments
from mrtm.evaluation.generator import SetConfig
from mrtm.evaluation.simulation import SimConfig, experiment_names

TINY = SetConfig(floors=2, offices_per_floor=6, participants_per_robot=3)


@pytest.fixture(scope="module")
def eval_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("seeds")
    assert mrtm_eval(["--sets", "2", "--seeds", "3", "--seed", "4", "--floors", "2",
                      "--offices", "6", "--participants", "3", "--knowledge", "ledger",
                      "--no-table1", "--differences", "--out", str(out)]) == 0
    return json.loads((out / "results.json").read_text()), \
        json.loads((out / "differences.json").read_text())


def test_each_seed_is_its_own_block_of_sets_and_the_spread_is_theirs(eval_out):
    results, _ = eval_out
    spread = results["seeds"]
    assert (spread["seeds"], spread["sets_per_seed"]) == (3, 2)
    assert [s["set_seeds"] for s in spread["per_seed"]] == [[4, 5], [6, 7], [8, 9]]
    # seed 1 of 3 is the evaluation of sets 6 and 7 on its own
    sims = {n: SimConfig(strategy=n, knowledge="ledger") for n in experiment_names()}
    alone = {n: aggregate(rows) for n, rows in run_experiments(TINY, 2, 6, sims).items()}
    assert spread["per_seed"][1]["coverage"] == {n: s["coverage"] for n, s in alone.items()}
    assert spread["per_seed"][1]["relations"] == seeds.relations(alone)
    for name in experiment_names():
        per = [s["coverage"][name] for s in spread["per_seed"]]
        c = spread["strategies"][name]["coverage"]
        assert (c["min"], c["max"]) == (min(per), max(per))
        assert c["mean"] == pytest.approx(sum(per) / 3, abs=1e-4)
        strict = spread["strategies"][name]["coverage_strict"]
        assert strict["mean"] <= c["mean"] + 1e-9
    # strategies average every set of every seed
    assert len(results["strategies"]["ordered"]["coverage_per_set"]) == 6
    for name, r in spread["relations"].items():
        assert r["holds"] == sum(s["relations"][name] for s in spread["per_seed"])
        assert r["share"] == pytest.approx(r["holds"] / 3, abs=1e-4) and r["of"] == 3


def test_every_difference_is_measured_against_ours(eval_out):
    results, diff = eval_out
    assert diff["sets"] == 6
    names = {row["name"] for row in diff["rows"]}
    assert {"own_knowledge_rule", "keep_one", "path_rule", "details_threshold",
            "idle_robots_travel", "participant_interests", "prior_knowledge"} <= names
    for row in diff["rows"]:
        assert row["paper"] and row["ours"] and row["strategies"]
        for name, entry in row["strategies"].items():
            alternatives = [k for k in entry if k != "ours"]
            assert alternatives, (row["name"], name)
            for label in alternatives:
                alt = entry[label]
                assert alt["coverage_change"] == pytest.approx(
                    alt["coverage"] - entry["ours"]["coverage"], abs=1e-4)
    # ours is the main evaluation's setting (ledger and kb plan alike)
    own = diff["rows"][0]["strategies"]["own_knowledge"]["ours"]
    assert own["coverage"] == results["strategies"]["own_knowledge"]["coverage"]


def test_one_seed_has_no_spread():
    assert seeds.spread([0.5]) == {"mean": 0.5, "sd": 0.0, "min": 0.5, "max": 0.5}
    with pytest.raises(ValueError, match="whole blocks"):
        seeds.blocks({"ordered": [None] * 5}, 2)
