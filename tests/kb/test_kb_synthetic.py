"""The padded ontology has Table 1's sizes, and Table 1's building reasons like the real one."""
from __future__ import annotations

from rdflib import Graph

from mrtm.evaluation.generator import generate_set
from mrtm.evaluation.table1 import TABLE1_SET
from mrtm.kb import KnowledgeBase
from mrtm.kb.synthetic import counts, synthetic_ontology
from mrtm.semantic import GuidedTour


def test_table_1_sizes_and_a_tour_on_the_generated_building(tmp_path):
    path = synthetic_ontology(tmp_path / "synthetic.ttl")
    onto = Graph().parse(path)
    assert {k: v for k, v in counts(onto).items() if k != "individuals"} == \
        {"classes": 316, "object_properties": 212, "data_properties": 47}
    test = generate_set(TABLE1_SET, seed=0)
    build = test.to_graph()
    assert abs(counts(build)["individuals"] - 1453) < 60
    kb = KnowledgeBase(path, robot="cobot1")
    kb.add_graph(build)
    assert {loc.floor for loc in kb.locations() if loc.kind == "office"} == set(range(1, 10))
    content = sorted(test.contents)[0]
    group = kb.robot("cobot1").participants
    assert len(group) == 5
    kb.record_tour(GuidedTour("t1", content, "cobot1", group, "2011-12-18T09:00:00"))
    assert all(content in kb.knowledge(p) for p in group)
