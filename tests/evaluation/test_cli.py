"""mrtm-eval end to end as a process, and results.json checked against docs/results.md."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

FIVE = ("random", "ordered", "interests", "own_knowledge", "others_knowledge")
SIX = FIVE + ("own_knowledge_paper",)      # and own knowledge by the paper's rule
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def bench_json(shared_once, kb_cache):
    """A results/bench.json whose Table 1 was measured on a small building (once a run)."""
    def make(folder):
        from mrtm.evaluation import table1
        from mrtm.evaluation.generator import SetConfig
        t1 = table1.measure(sets=1, config=SetConfig(floors=2, offices_per_floor=8),
                            ontology_tours=2, baseline_tours=1)
        (folder / "bench.json").write_text(json.dumps({"table1": t1,
                                                       **table1.bench_sections(t1)}))
    return shared_once("eval-bench", make) / "bench.json"


@pytest.fixture(scope="module")
def run(shared_once, kb_cache, bench_json):
    """One mrtm-eval run for every test that reads it (once a run): its folder, stdout."""
    def make(folder):
        argv = [sys.executable, "-m", "mrtm.evaluation.cli", "--sets", "2", "--robots", "2",
                "--participants", "3", "--seed", "5", "--out", str(folder / "eval"),
                "--floors", "3", "--offices", "6", "--jobs", "2", "--beyond",
                "--beyond-sets", "1", "--window", "10", "--table1-from", str(bench_json)]
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=240,
                              env=dict(os.environ, MRTM_CACHE_DIR=str(kb_cache)))
        assert proc.returncode == 0, proc.stderr
        (folder / "stdout.txt").write_text(proc.stdout, encoding="utf-8")
    folder = shared_once("eval-run", make)
    return folder / "eval", (folder / "stdout.txt").read_text(encoding="utf-8")


def _nulls_have_reasons(obj, where="results"):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if v is None:
                assert f"{k}_why" in obj, f"{where}.{k} is null without {k}_why"
            _nulls_have_reasons(v, f"{where}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _nulls_have_reasons(v, f"{where}[{i}]")


def test_results_json_matches_the_spec(run):
    out, _ = run
    data = json.loads((out / "results.json").read_text())
    cfg = data["config"]
    assert (cfg["sets"], cfg["robots"], cfg["participants_per_robot"], cfg["floors"],
            cfg["seed"]) == (2, 2, 3, 3, 5)
    for key in ("sets", "robots", "participants_per_robot", "floors", "seed"):
        assert type(cfg[key]) is int
    assert set(data["strategies"]) == set(SIX)
    for name in SIX:
        s = data["strategies"][name]
        assert isinstance(s["coverage"], float) and 0.0 <= s["coverage"] <= 1.0
        # the strict metric counts content no robot knows too: never above the paper's
        assert isinstance(s["coverage_strict"], float)
        assert 0.0 <= s["coverage_strict"] <= s["coverage"] + 1e-9
        assert isinstance(s["transfers_per_participant"], float)
        assert s["transfers_per_participant"] >= 0.0
        curve = s["curve"]
        assert len(curve) >= 11
        assert all(isinstance(p, list) and len(p) == 2 for p in curve)
        xs, ys = [p[0] for p in curve], [p[1] for p in curve]
        assert xs[0] == 0.0 and xs[-1] == 1.0 and xs == sorted(xs)
        assert all(0.0 <= y <= 1.0 for y in ys) and ys == sorted(ys)
        assert ys[-1] == pytest.approx(s["coverage"], abs=1e-3)
    assert data["strategies"]["random"]["transfers_per_participant"] == 0.0
    _nulls_have_reasons(data)


def test_each_strategy_is_reported_against_the_best_possible(run):
    out, stdout = run
    data = json.loads((out / "results.json").read_text())
    bound = data["bound"]
    models = bound["models"]
    assert set(models) == {"moves", "fixed", "given"}
    for m in models.values():
        assert len(m["coverage_per_set"]) == 2 and m["exact_sets"] == 2
        assert m["solve_s_max"] >= m["solve_s_mean"] > 0
    # no window: moving at will hears every relevant item; the rest are below it
    assert models["moves"]["coverage_per_set"] == [1.0, 1.0]
    for a, b in zip(models["given"]["coverage_per_set"], models["fixed"]["coverage_per_set"]):
        assert a <= b <= 1.0
    for name in SIX:
        s, cov = bound["strategies"][name], data["strategies"][name]["coverage"]
        assert s["share_of_best"] == pytest.approx(cov, abs=1e-3)
        assert s["points_below_best"] == pytest.approx(100 * (1 - cov), abs=0.01)
        assert len(s["share_of_best_per_seed"]) == 1
        own = models[s["own_bound"]]["coverage_per_set"]
        per_set = data["strategies"][name]["coverage_per_set"]
        assert all(c <= b + 1e-4 for c, b in zip(per_set, own)), (name, per_set, own)
    assert bound["strategies"]["ordered"]["own_bound"] == "given"
    assert bound["strategies"]["interests"]["own_bound"] == "fixed"
    assert data["targets"]["others_knowledge_points_below_best"] == \
        bound["strategies"]["others_knowledge"]["points_below_best"]
    assert "best possible: moves 100.0%" in stdout
    assert "exact on 2 of 2 sets" in stdout
    rule = bound["detail_rule"]       # every detail told: others' knowledge at the bound
    assert rule["coverage"] == pytest.approx(data["strategies"]["others_knowledge"]["coverage"],
                                             abs=1e-4)
    assert rule["coverage_all_details"] == 1.0
    assert rule["tour_length_all_details_s"] > 0 and rule["tour_length_s"] > 0


def test_a_tour_window_is_measured_against_the_bound_with_that_window(run):
    out, stdout = run
    study = json.loads((out / "window.json").read_text())
    w = study["windows"]["10"]
    assert w["window_s"] == 600.0
    low, high = w["items_per_guide"]
    assert 20 < low <= high <= 20 + 4          # 20 items of 30 s and the fullest office
    for name in SIX:
        s = w["strategies"][name]
        assert 0 < s["told_per_guide"] <= high
        assert s["coverage"] <= w["bound"]["moves"]["coverage"] + 1e-4
        assert 0 < s["share_of_best"] <= s["share_of_own_bound"] + 1e-4 <= 1.0 + 2e-4
    assert w["bound"]["given"]["coverage"] <= w["bound"]["fixed"]["coverage"] <= \
        w["bound"]["moves"]["coverage"] <= 1.0
    assert "10 min window: best possible" in stdout


def test_figures_are_written_and_table1_is_the_benchmarks(run, bench_json):
    out, stdout = run
    for name in ("fig9.png", "fig10.png", "fig_tradeoff.png", "fig_fairness.png"):
        assert (out / name).read_bytes()[:8] == PNG, name
    table = json.loads((out / "table1.json").read_text())
    bench = json.loads(bench_json.read_text())
    assert table == dict(bench["table1"], source=str(bench_json))
    _nulls_have_reasons(table)
    assert "Class count" in stdout
    beyond = json.loads((out / "beyond.json").read_text())
    assert set(beyond["scale"]["robots"]["ordered"]) == {"2", "4", "6", "10"}
    assert beyond["tradeoff"]["own_knowledge"][0]["transfer_cost"] == 0.0


def test_table1_is_measured_once_at_the_papers_sizes(bench_json):
    bench = json.loads(bench_json.read_text())
    table, reasoning = bench["table1"], bench["reasoning"]
    assert {k: table["ontology"][k] for k in ("classes", "object_properties",
                                              "data_properties")} == \
        {"classes": 316, "object_properties": 212, "data_properties": 47}
    # the benchmark's reasoning figures are the table's, not a second measurement
    assert (reasoning["classes"], reasoning["individuals"], reasoning["init_ms"],
            reasoning["update_ms_avg"]) == (316, table["generated"]["individuals"],
                                            table["generated"]["init_ms"],
                                            table["generated"]["execution_ms_avg"])
    assert table["generated"]["execution_n"] > 0 and table["baseline"]["n"] == 1
    for key in ("baseline_full_owlrl_init_ms", "baseline_full_owlrl_update_ms_avg"):
        assert reasoning[key] > 0
    ex = bench["exchange"]
    assert ex["knowledge_equal_after_exchange"] and ex["bytes_nothing_new"] == 0
    assert ex["bytes_first_delta"] > ex["bytes_per_new_tour"] > 0
    _nulls_have_reasons(bench)


def test_table1_from_a_file_without_one_is_named(tmp_path):
    empty = tmp_path / "bench.json"
    empty.write_text("{}")
    proc = subprocess.run([sys.executable, "-m", "mrtm.evaluation.cli", "--sets", "1",
                           "--floors", "2", "--offices", "4", "--knowledge", "ledger",
                           "--table1-from", str(empty), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True, timeout=240)
    assert proc.returncode != 0 and "no Table 1 there" in proc.stderr
    assert "make bench" in proc.stderr


def test_bad_arguments_exit_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "mrtm.evaluation.cli", "--floors", "12",
                           "--out", str(tmp_path)], capture_output=True, text=True)
    assert proc.returncode == 2 and "floors" in proc.stderr


def test_the_knowledge_mode_is_an_option_and_changes_no_result(tmp_path, kb_cache):
    results = {}
    for mode in ("kb", "ledger"):
        out = tmp_path / mode
        argv = [sys.executable, "-m", "mrtm.evaluation.cli", "--sets", "1", "--robots", "3",
                "--participants", "2", "--floors", "2", "--offices", "6", "--no-table1",
                "--jobs", "1", "--knowledge", mode, "--out", str(out)]
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=240,
                              env=dict(os.environ, MRTM_CACHE_DIR=str(kb_cache)))
        assert proc.returncode == 0, proc.stderr
        results[mode] = json.loads((out / "results.json").read_text())
    assert results["ledger"]["config"]["simulation"]["knowledge"] == "ledger"
    assert results["kb"]["config"]["simulation"]["knowledge"] == "kb"
    # own knowledge by the paper's rule reads what each guide covered from the knowledge
    # base's tours (KnowledgeBase.covered) or from the ledger: the same
    for name in SIX:
        kb, ledger = results["kb"]["strategies"][name], results["ledger"]["strategies"][name]
        for key in ("coverage", "transfers_per_participant", "curve"):
            assert kb[key] == ledger[key], (name, key)
    assert results["ledger"]["strategies"]["own_knowledge"]["tour_records_shipped_per_told"] == 0
    assert 0 < results["kb"]["strategies"]["own_knowledge"]["tour_records_shipped_per_told"] <= 2
