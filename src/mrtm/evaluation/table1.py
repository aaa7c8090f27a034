"""Table 1 of the paper, measured once: the ``reasoning`` and ``exchange`` parts of
results/bench.json come from here, and ``mrtm-eval`` reuses them (``--table1-from``).

Everything is at the paper's sizes: the Guided Tour ontology padded to 316 classes, 212
object and 47 data properties (``mrtm.kb.synthetic``), and test sets from the evaluation's
generator on a building of ``TABLE1_SET`` (about the paper's 1453 individuals).

* ``ontology``: the padded ontology alone: its counts; ``init_ms`` its classification (owlrl
  closure and rule compilation, cache bypassed), ``init_cached_ms`` a KnowledgeBase from the
  cached compilation, ``execution_ms_avg`` one guided tour recorded and inferred on it.
* ``generated``: per test set, a KnowledgeBase with the set loaded (``init_ms``: asserting
  and closing the set's triples), then the simulated tour of the ``others_knowledge``
  experiment with every robot's KB holding the whole set (``SimConfig.full_kb``):
  ``execution_ms_avg`` is the average cost of one recorded tour, ``exchange_ms_avg`` of one
  imported delta; averages over the sets.
* ``baseline``: a full owlrl closure (plus the SWRL rules as SPARQL, which owlrl lacks) of
  the first set, at start and after each of a few new tours, in the same run.
* ``exchange``: on the first set, the bytes of a delta after ten tours, per new tour, and
  when nothing is new.

The paper's numbers (Protégé/Pellet in 2012) are given beside ours under ``paper``.
"""
from __future__ import annotations

import logging
import statistics
import tempfile
import time
from pathlib import Path

from rdflib import Graph, Literal

from mrtm.evaluation.generator import SetConfig, TestSet, generate_set
from mrtm.evaluation.simulation import SimConfig, simulate
from mrtm.kb import ONTOLOGY_FILE, KnowledgeBase
from mrtm.kb.oracle import rule_to_sparql
from mrtm.kb.synthetic import counts, synthetic_ontology
from mrtm.kb.tbox import compile_ontology, full_owlrl_closure
from mrtm.kb.vocab import DATA, GT, RDF, XSD
from mrtm.semantic.concepts import GuidedTour

log = logging.getLogger(__name__)

__all__ = ["PAPER", "TABLE1_SET", "measure", "bench_sections", "format_table"]

PAPER = {"ontology": {"classes": 316, "object_properties": 212, "data_properties": 47,
                      "individuals": 0, "init_ms": 848, "execution_ms_avg": 320},
         "generated": {"individuals": 1453, "init_ms": 1035, "execution_ms_avg": 836}}

TABLE1_SET = SetConfig(offices_per_floor=63)
"""Nine floors of 63 offices: 1457 individuals on average over seeds 0-9 (paper: 1453)."""


def _ms(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


def _stamp(i: int) -> str:
    return f"2011-12-18T{8 + i // 60:02d}:{i % 60:02d}:00"


def _ontology_row(onto: Path, tours: int) -> dict:
    sizes = counts(Graph().parse(onto, format="turtle"))
    start = time.perf_counter()
    compile_ontology([onto], use_cache=False)
    cold = _ms(start)
    compile_ontology([onto])
    start = time.perf_counter()
    kb = KnowledgeBase(onto, robot="cobot1")
    cached = _ms(start)
    updates = []
    for i in range(tours):
        kb.record_tour(GuidedTour(f"probe{i}", f"probe_content{i}", "cobot1", ("probe_user",),
                                  _stamp(i)))
        updates.append(kb.last_update_ms)
    return {**sizes, "init_ms": round(cold, 1), "init_cached_ms": round(cached, 1),
            "execution_ms_avg": round(statistics.fmean(updates), 3), "execution_n": tours}


def _set_row(onto: Path, test: TestSet) -> dict:
    graph = test.to_graph()
    start = time.perf_counter()
    kb = KnowledgeBase(onto, robot=test.robots[0].id)
    kb.add_graph(graph)
    init = _ms(start)
    sizes = counts(graph)
    result = simulate(test, SimConfig(strategy="others_knowledge", full_kb=True,
                                      ontology=str(onto)))
    return {"individuals": sizes["individuals"],
            "individuals_with_tours": sizes["individuals"] + len(result.provided),
            "init_ms": init, "update_ms": result.update_ms, "delta_ms": result.delta_ms,
            "closed_triples": len(kb.graph)}


def _tour(test: TestSet, robot: str, contents: list[str], i: int) -> GuidedTour:
    group = next(r.participants for r in test.robots if r.id == robot)
    return GuidedTour(f"{robot}_tour{i}", contents[i % len(contents)], robot, group, _stamp(i))


def _exchange(onto: Path, test: TestSet) -> dict:
    graph = test.to_graph()
    a = KnowledgeBase(onto, robot="cobot1")
    a.add_graph(graph)
    b = KnowledgeBase(onto, robot="cobot2")
    b.add_graph(graph)
    contents = sorted(test.contents)
    for i in range(10):
        a.record_tour(_tour(test, "cobot1", contents, i))
    first = a.export_delta("cobot2")
    b.import_delta(first)
    per_tour = []
    for i in range(10, 20):
        a.record_tour(_tour(test, "cobot1", contents, i))
        delta = a.export_delta("cobot2")
        b.import_delta(delta)
        per_tour.append(len(delta))
    nothing = a.export_delta("cobot2")
    people = test.robots[0].participants
    adds = []
    for i in range(20):
        start = time.perf_counter()
        a.add_participant("cobot1", f"late{i}")
        adds.append(_ms(start))
    start = time.perf_counter()
    a.remove_participant("cobot1", "late0")
    remove_ms = _ms(start)
    return {"bytes_first_delta": len(first),
            "bytes_per_new_tour": round(statistics.fmean(per_tour), 1),
            "bytes_nothing_new": len(nothing), "first_delta_tours": 10,
            "new_tours_n": len(per_tour),
            "knowledge_equal_after_exchange": all(a.knowledge(p) == b.knowledge(p)
                                                  for p in people),
            "participant_add_ms_avg": round(statistics.fmean(adds), 3),
            "participant_remove_ms": round(remove_ms, 3)}


def _baseline(onto: Path, test: TestSet, tours: int) -> dict:
    g = Graph()
    g.parse(onto, format="turtle")
    g += test.to_graph()
    rules = [rule_to_sparql(r) for r in compile_ontology([onto]).swrl]

    def close():
        for _ in range(3):
            size = len(g)
            full_owlrl_closure(g)
            for r in rules:
                g.update(r)
            if len(g) == size:
                return

    start = time.perf_counter()
    close()
    init = _ms(start)
    contents = sorted(test.contents)
    robot = test.robots[0]
    updates = []
    for i in range(tours):
        t = DATA[f"baseline_tour{i}"]
        g.add((t, RDF.type, GT.GuidedTour))
        g.add((t, GT.hasContent, DATA[contents[i % len(contents)]]))
        g.add((DATA[robot.id], GT.hasActivity, t))
        g.add((t, GT.timestamp, Literal(_stamp(i), datatype=XSD.dateTime)))
        start = time.perf_counter()
        close()
        updates.append(_ms(start))
    return {"full_owlrl_init_ms": round(init, 1),
            "full_owlrl_update_ms_avg": round(statistics.fmean(updates), 1),
            "n": tours,
            "method": "owlrl DeductiveClosure + SWRL rules as SPARQL updates, whole graph"}


def measure(sets: int = 10, seed: int = 0, config: SetConfig = TABLE1_SET,
            ontology_tours: int = 20, baseline_tours: int = 2) -> dict:
    """Table 1 over ``sets`` generated sets of ``config`` (see the module docstring)."""
    with tempfile.TemporaryDirectory(prefix="mrtm-table1-") as tmp:
        onto = synthetic_ontology(Path(tmp) / "synthetic_guided_tour.ttl", seed=seed)
        ontology = _ontology_row(onto, ontology_tours)
        tests = [generate_set(config, seed + k) for k in range(sets)]
        rows = [_set_row(onto, t) for t in tests]
        exchange = _exchange(onto, tests[0])
        baseline = _baseline(onto, tests[0], baseline_tours)
    updates = [ms for r in rows for ms in r["update_ms"]]
    deltas = [ms for r in rows for ms in r["delta_ms"]]

    def avg(key: str, digits: int = 1):
        return round(statistics.fmean(r[key] for r in rows), digits)

    generated = {"sets": sets, "seed": seed, "set_config": config.to_dict(),
                 "individuals": avg("individuals"),
                 "individuals_with_tours": avg("individuals_with_tours"),
                 "init_ms": avg("init_ms"),
                 "execution_ms_avg": round(statistics.fmean(updates), 3),
                 "execution_ms_p50": round(statistics.median(updates), 3),
                 "execution_ms_max": round(max(updates), 3), "execution_n": len(updates),
                 "exchange_ms_avg": round(statistics.fmean(deltas), 3) if deltas else None,
                 "exchange_n": len(deltas), "closed_triples": avg("closed_triples", 0)}
    if not deltas:
        generated["exchange_ms_avg_why"] = "no exchange took place in these tours"
    return {"ontology": ontology, "generated": generated, "baseline": baseline,
            "exchange": exchange, "paper": PAPER,
            "guided_tour_ontology": counts(Graph().parse(ONTOLOGY_FILE, format="turtle")),
            "method": "mrtm.kb KnowledgeBase: owlrl closure of the ontology once (cached), "
                      "SWRL and OWL RL instance rules in the incremental engine"}


def bench_sections(table: dict) -> dict:
    """results/bench.json's ``reasoning`` and ``exchange`` (docs/results.md) from a table."""
    o, g, b = table["ontology"], table["generated"], table["baseline"]
    reasoning = {
        "classes": o["classes"], "object_properties": o["object_properties"],
        "data_properties": o["data_properties"], "individuals": g["individuals"],
        "init_ms": g["init_ms"], "update_ms_avg": g["execution_ms_avg"],
        "baseline_full_owlrl_init_ms": b["full_owlrl_init_ms"],
        "baseline_full_owlrl_update_ms_avg": b["full_owlrl_update_ms_avg"],
        "baseline_n": b["n"], "update_n": g["execution_n"],
        "update_ms_p50": g["execution_ms_p50"], "update_ms_max": g["execution_ms_max"],
        "ontology_init_ms": o["init_ms"], "ontology_init_cached_ms": o["init_cached_ms"],
        "closed_triples": g["closed_triples"], "sets": g["sets"],
        "method": table["method"], "baseline_method": b["method"]}
    return {"reasoning": reasoning, "exchange": dict(table["exchange"])}


def format_table(table: dict) -> str:
    """Table 1 as text, ours beside the paper's."""
    o, g, p = table["ontology"], table["generated"], table["paper"]
    rows = [("Robotics ontology", "", ""),
            ("Class count", o["classes"], p["ontology"]["classes"]),
            ("Object property count", o["object_properties"], p["ontology"]["object_properties"]),
            ("Data property count", o["data_properties"], p["ontology"]["data_properties"]),
            ("Individual count", o["individuals"], p["ontology"]["individuals"]),
            ("Classification during initialization (ms)", o["init_ms"], p["ontology"]["init_ms"]),
            ("Avg. classification during execution (ms)", o["execution_ms_avg"],
             p["ontology"]["execution_ms_avg"]),
            ("Generated building tours used for simulation", "", ""),
            (f"Avg. individual count for {g['sets']} experiments (with tours)",
             f"{g['individuals']} ({g['individuals_with_tours']})", p["generated"]["individuals"]),
            ("Classification during initialization (ms)", g["init_ms"], p["generated"]["init_ms"]),
            ("Avg. classification during execution (ms)", g["execution_ms_avg"],
             p["generated"]["execution_ms_avg"]),
            ("Avg. classification of an exchange delta (ms)", g["exchange_ms_avg"], "-")]
    width = max(len(r[0]) for r in rows)
    lines = [f"{'':{width}}  {'mrtm':>14}  {'paper':>8}"]
    for name, ours, theirs in rows:
        lines.append(f"{name:{width}}  {str(ours):>14}  {str(theirs):>8}")
    return "\n".join(lines)
