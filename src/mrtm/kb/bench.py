"""Benchmark of the knowledge base at Table 1's sizes: ``run()`` gives the ``reasoning`` and
``exchange`` parts of ``results/bench.json`` (spec/results.md); ``python -m mrtm.kb.bench``
prints them as JSON.

``init_ms``: a KnowledgeBase from the cached compiled ontology plus the generated building
asserted and closed (Turtle parsing apart, in ``init_parse_ms``). ``update_ms_avg``: one new
guided tour recorded and its consequences inferred, averaged over a simulated tour. The
baseline is a full owlrl closure (plus the SWRL rules as SPARQL, which owlrl lacks) of the
same graph, at start and after a new tour, measured in the same run on fewer tours.
"""
from __future__ import annotations

import json
import logging
import statistics
import sys
import tempfile
import time
from pathlib import Path

from rdflib import Graph, Literal

from mrtm.kb.kb import KnowledgeBase
from mrtm.kb.oracle import rule_to_sparql
from mrtm.kb.synthetic import building, counts, synthetic_ontology
from mrtm.kb.tbox import compile_ontology, full_owlrl_closure
from mrtm.kb.vocab import DATA, GT, RDF, XSD
from mrtm.semantic.concepts import GuidedTour

log = logging.getLogger(__name__)

__all__ = ["run", "main"]


def _ms(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


def _stamp(i: int) -> str:
    return f"2011-12-18T{8 + i // 60:02d}:{i % 60:02d}:00"


def _tour(kb: KnowledgeBase, robot: str, contents: list[str], i: int) -> GuidedTour:
    people = kb.robot(robot).participants
    return GuidedTour(f"{robot}_tour{i}", contents[i % len(contents)], robot, people, _stamp(i))


def _baseline(onto: Path, build: Graph, swrl, tours: int) -> dict:
    g = Graph()
    g.parse(onto, format="turtle")
    g += build
    rules = [rule_to_sparql(r) for r in swrl]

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
    updates = []
    for i in range(tours):
        t = DATA[f"baseline_tour{i}"]
        g.add((t, RDF.type, GT.GuidedTour))
        g.add((t, GT.hasContent, DATA[f"Content{i}"]))
        g.add((DATA.cobot1, GT.hasActivity, t))
        g.add((t, GT.timestamp, Literal(_stamp(i), datatype=XSD.dateTime)))
        start = time.perf_counter()
        close()
        updates.append(_ms(start))
    knows = len(set(g.subject_objects(GT.hasKnowledge)))
    return {"init_ms": init, "update_ms": updates, "knowledge_pairs": knows}


def run(baseline_tours: int = 2, tours: int = 100, seed: int = 0) -> dict:
    """Measure and return {"reasoning": {...}, "exchange": {...}}."""
    with tempfile.TemporaryDirectory(prefix="mrtm-kb-bench-") as tmp:
        onto = synthetic_ontology(Path(tmp) / "synthetic_guided_tour.ttl", seed=seed)
        ontology_graph = Graph().parse(onto, format="turtle")
        build = building(ontology_graph, seed=seed)
        sizes = counts(ontology_graph)
        sizes["individuals"] = counts(ontology_graph + build)["individuals"]
        start = time.perf_counter()
        compiled = compile_ontology([onto], use_cache=False)
        cold_ms = _ms(start)
        compile_ontology([onto])                       # fill the cache
        text = build.serialize(format="turtle")
        start = time.perf_counter()
        Graph().parse(data=text, format="turtle")
        parse_ms = _ms(start)
        inits = []
        for _ in range(3):
            start = time.perf_counter()
            kb = KnowledgeBase(onto, robot="cobot1")
            kb.add_graph(build)
            inits.append(_ms(start))
        contents = sorted(c.id for c in kb.contents())
        updates = []
        for i in range(tours):
            tour = _tour(kb, "cobot1", contents, i)
            start = time.perf_counter()
            kb.record_tour(tour)
            updates.append(_ms(start))
        members = []
        for i in range(20):
            start = time.perf_counter()
            kb.add_participant("cobot1", f"late{i}")
            members.append(_ms(start))
        start = time.perf_counter()
        kb.remove_participant("cobot1", "late0")
        remove_ms = _ms(start)

        # exchange: cobot1 gives 10 tours, then one tour a delta
        a = KnowledgeBase(onto, robot="cobot1")
        a.add_graph(build)
        b = KnowledgeBase(onto, robot="cobot2")
        b.add_graph(build)
        for i in range(10):
            a.record_tour(_tour(a, "cobot1", contents, i))
        first = a.export_delta("cobot2")
        b.import_delta(first)
        per_tour = []
        for i in range(10, 20):
            a.record_tour(_tour(a, "cobot1", contents, i))
            delta = a.export_delta("cobot2")
            b.import_delta(delta)
            per_tour.append(len(delta))
        nothing = a.export_delta("cobot2")
        people = a.robot("cobot1").participants
        same = all(a.knowledge(p) == b.knowledge(p) for p in people)

        base = _baseline(onto, build, compiled.swrl, baseline_tours)
    reasoning = {
        **sizes,
        "init_ms": round(statistics.median(inits), 2),
        "update_ms_avg": round(statistics.fmean(updates), 3),
        "baseline_full_owlrl_init_ms": round(base["init_ms"], 1),
        "baseline_full_owlrl_update_ms_avg": round(statistics.fmean(base["update_ms"]), 1),
        "baseline_n": len(base["update_ms"]),
        "update_n": len(updates),
        "update_ms_p50": round(statistics.median(updates), 3),
        "update_ms_max": round(max(updates), 3),
        "participant_add_ms_avg": round(statistics.fmean(members), 3),
        "participant_remove_ms": round(remove_ms, 3),
        "init_n": len(inits),
        "init_parse_ms": round(parse_ms, 1),
        "init_cold_ontology_compile_ms": round(cold_ms, 1),
        "asserted_triples": len(ontology_graph) + len(build),
        "closed_triples": len(kb.graph),
        "method": "owlrl closure of the ontology once (cached by fingerprint); SWRL + OWL RL "
                  "instance rules compiled to an indexed delta-only engine",
        "baseline_method": "owlrl DeductiveClosure + SWRL rules as SPARQL updates, whole graph",
    }
    exchange = {
        "bytes_first_delta": len(first),
        "bytes_per_new_tour": round(statistics.fmean(per_tour), 1),
        "bytes_nothing_new": len(nothing),
        "first_delta_tours": 10,
        "new_tours_n": len(per_tour),
        "knowledge_equal_after_exchange": same,
    }
    return {"reasoning": reasoning, "exchange": exchange}


def main(argv: list[str] | None = None) -> int:
    """Print ``run()`` as JSON."""
    logging.basicConfig(level=logging.WARNING)
    print(json.dumps(run(), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
