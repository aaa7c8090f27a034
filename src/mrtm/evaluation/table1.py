"""Table 1 of the paper: reasoning metrics of the ontology and of the generated test sets.

Two parts, as in the paper:

* ``ontology``: the Guided Tour ontology alone (``ontologies/guided_tour.ttl``): named
  classes, object and data properties, individuals; ``init_ms`` its classification
  (owlrl closure and rule compilation, cache bypassed), ``init_cached_ms`` a
  KnowledgeBase from the cached compilation, ``execution_ms_avg`` one guided tour recorded
  and inferred on it.
* ``generated``: per test set, a KnowledgeBase with the set loaded (``init_ms``: asserting
  and closing the set's triples), then the simulated tour of the ``others_knowledge``
  experiment run with every robot's KB holding the whole set (``SimConfig.full_kb``):
  ``execution_ms_avg`` is the average cost of one recorded tour, ``exchange_ms_avg`` of
  one imported delta. ``individuals`` counts the set's individuals; ``individuals_with_tours``
  adds the GuidedTour individuals of the tour. Averages over the sets.

The paper's numbers (Protégé/Pellet in 2012) are given beside ours under ``paper``.
"""
from __future__ import annotations

import logging
import statistics
import time

from rdflib import Graph

from mrtm.evaluation.generator import SetConfig, generate_set
from mrtm.evaluation.simulation import SimConfig, simulate
from mrtm.kb import ONTOLOGY_FILE, KnowledgeBase
from mrtm.kb.synthetic import counts
from mrtm.kb.tbox import compile_ontology
from mrtm.semantic.concepts import GuidedTour

log = logging.getLogger(__name__)

__all__ = ["PAPER", "measure", "format_table"]

PAPER = {"ontology": {"classes": 316, "object_properties": 212, "data_properties": 47,
                      "individuals": 0, "init_ms": 848, "execution_ms_avg": 320},
         "generated": {"individuals": 1453, "init_ms": 1035, "execution_ms_avg": 836}}


def _ms(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


def _ontology_row(tours: int = 20) -> dict:
    sizes = counts(Graph().parse(ONTOLOGY_FILE, format="turtle"))
    start = time.perf_counter()
    compile_ontology([ONTOLOGY_FILE], use_cache=False)
    cold = _ms(start)
    compile_ontology([ONTOLOGY_FILE])
    start = time.perf_counter()
    kb = KnowledgeBase(robot="cobot1")
    cached = _ms(start)
    updates = []
    for i in range(tours):
        kb.record_tour(GuidedTour(f"probe{i}", f"probe_content{i}", "cobot1", ("probe_user",),
                                  "2011-12-18T07:30:00"))
        updates.append(kb.last_update_ms)
    return {**sizes, "init_ms": round(cold, 1), "init_cached_ms": round(cached, 1),
            "execution_ms_avg": round(statistics.fmean(updates), 3)}


def _set_row(config: SetConfig, seed: int) -> dict:
    test = generate_set(config, seed)
    graph = test.to_graph()
    start = time.perf_counter()
    kb = KnowledgeBase(robot=test.robots[0].id)
    kb.add_graph(graph)
    init = _ms(start)
    sizes = counts(graph)
    result = simulate(test, SimConfig(strategy="others_knowledge", full_kb=True))
    tours = len(result.provided)
    return {**sizes, "individuals_with_tours": sizes["individuals"] + tours,
            "init_ms": init, "execution_ms_avg": statistics.fmean(result.update_ms),
            "exchange_ms_avg": (statistics.fmean(result.delta_ms) if result.delta_ms
                                else None),
            "closed_triples": len(kb.graph)}


def measure(config: SetConfig = SetConfig(), sets: int = 10, seed: int = 0) -> dict:
    """Table 1 for ``sets`` generated sets (see the module docstring)."""
    onto = _ontology_row()
    rows = [_set_row(config, seed + k) for k in range(sets)]

    def avg(key: str, digits: int = 1):
        values = [r[key] for r in rows if r[key] is not None]
        return round(statistics.fmean(values), digits) if values else None

    generated = {"sets": sets,
                 "individuals": avg("individuals"),
                 "individuals_with_tours": avg("individuals_with_tours"),
                 "init_ms": avg("init_ms"),
                 "execution_ms_avg": avg("execution_ms_avg", 3),
                 "exchange_ms_avg": avg("exchange_ms_avg", 3),
                 "closed_triples": avg("closed_triples", 0)}
    if generated["exchange_ms_avg"] is None:
        generated["exchange_ms_avg_why"] = "no exchange took place in these tours"
    return {"ontology": onto, "generated": generated, "paper": PAPER,
            "method": "mrtm.kb KnowledgeBase: owlrl closure of the ontology once (cached), "
                      "SWRL and OWL RL instance rules in the incremental engine"}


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
