"""mrtm-eval end to end as a process, and results.json checked against spec/results.md."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

FIVE = ("random", "ordered", "interests", "own_knowledge", "others_knowledge")
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory, kb_cache):
    out = tmp_path_factory.mktemp("eval")
    argv = [sys.executable, "-m", "mrtm.evaluation.cli", "--sets", "2", "--robots", "2",
            "--participants", "3", "--seed", "5", "--out", str(out), "--floors", "3",
            "--offices", "6", "--jobs", "2", "--beyond", "--beyond-sets", "1"]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=240,
                          env=dict(os.environ, MRTM_CACHE_DIR=str(kb_cache)))
    assert proc.returncode == 0, proc.stderr
    return out, proc.stdout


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
    assert set(data["strategies"]) == set(FIVE)
    for name in FIVE:
        s = data["strategies"][name]
        assert isinstance(s["coverage"], float) and 0.0 <= s["coverage"] <= 1.0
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


def test_figures_and_table1_are_written(run):
    out, stdout = run
    for name in ("fig9.png", "fig10.png", "fig_tradeoff.png", "fig_fairness.png"):
        assert (out / name).read_bytes()[:8] == PNG, name
    table = json.loads((out / "table1.json").read_text())
    for key in ("classes", "object_properties", "data_properties", "individuals", "init_ms",
                "execution_ms_avg"):
        assert table["ontology"][key] >= 0
    assert table["generated"]["individuals"] > 0 and table["generated"]["init_ms"] > 0
    _nulls_have_reasons(table)
    assert "Class count" in stdout
    beyond = json.loads((out / "beyond.json").read_text())
    assert set(beyond["scale"]["robots"]["ordered"]) == {"2", "4", "6", "10"}
    assert beyond["tradeoff"]["own_knowledge"][0]["transfer_cost"] == 0.0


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
    for name in FIVE:
        kb, ledger = results["kb"]["strategies"][name], results["ledger"]["strategies"][name]
        for key in ("coverage", "transfers_per_participant", "curve"):
            assert kb[key] == ledger[key], (name, key)
    assert results["ledger"]["strategies"]["own_knowledge"]["tour_records_shipped_per_told"] == 0
    assert 0 < results["kb"]["strategies"]["own_knowledge"]["tour_records_shipped_per_told"] <= 2
