"""Random updates: the incremental engine equals the SPARQL oracle; concepts read back."""
from __future__ import annotations

import os

from hypothesis import HealthCheck, given, settings, strategies as st

from mrtm.kb import GT, KnowledgeBase
from mrtm.kb import oracle
from swrl_sparql import PAPER_RULES
from mrtm.kb.vocab import DATA, RDF
from mrtm.semantic import GuidedTour

ROBOTS = [DATA[f"R{i}"] for i in range(2)]
USERS = [DATA[f"U{i}"] for i in range(3)]
TOURS = [DATA[f"T{i}"] for i in range(3)]
CONTENT = [DATA[f"C{i}"] for i in range(3)]

triples = st.one_of(
    st.tuples(st.sampled_from(ROBOTS), st.just(GT.hasParticipant), st.sampled_from(USERS)),
    st.tuples(st.sampled_from(ROBOTS), st.just(GT.hasActivity), st.sampled_from(TOURS)),
    st.tuples(st.sampled_from(TOURS), st.just(GT.hasTourGuide), st.sampled_from(ROBOTS)),
    st.tuples(st.sampled_from(TOURS), st.just(GT.hasContent), st.sampled_from(CONTENT)),
    st.tuples(st.sampled_from(TOURS), st.just(GT.hasTourParticipant), st.sampled_from(USERS)),
    st.tuples(st.sampled_from(USERS), st.just(GT.hasKnowledge), st.sampled_from(CONTENT)),
    st.tuples(st.sampled_from(ROBOTS), st.just(RDF.type),
              st.sampled_from([GT.Companion, GT.Receptionist])),
    st.tuples(st.sampled_from(USERS), st.just(RDF.type), st.just(GT.User)),
)
updates = st.lists(st.tuples(st.booleans(), st.lists(triples, min_size=1, max_size=4)),
                   min_size=1, max_size=12)


@settings(max_examples=int(os.environ.get("MRTM_KB_EXAMPLES", "12")), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(updates)
def test_incremental_equals_the_sparql_oracle(steps):
    kb = KnowledgeBase()
    base = set(kb.engine.asserted)
    model: set = set()                      # what should be asserted, beside the ontology
    for add, batch in steps:
        if add:
            kb.add(batch)
            model |= set(batch)
        else:
            kb.remove(batch)
            model -= set(batch)
    assert kb.engine.asserted == base | model
    expected = oracle.closure(kb.engine.asserted, PAPER_RULES)
    assert kb.engine.facts == expected
    assert set(kb.graph) == expected


def test_concepts_built_from_the_graph(example_kb):
    kb = example_kb
    (lab,) = [c for c in kb.contents() if c.id == "Robotics_lab"]
    assert (lab.topic, lab.level, lab.location) == ("research", "introduction", "Office-7412")
    assert lab.details == ("Robotics_people", "Robotics_projects")
    assert lab.information.startswith("Research on the scientific")
    assert {c.id: c.level for c in kb.contents()}["Robotics_people"] == "details"
    locs = {loc.id: loc for loc in kb.locations()}
    assert (locs["Office-7412"].floor, locs["Office-7412"].x, locs["Office-7412"].kind) == \
        (7, 41.0, "office")
    assert locs["Elevator-7"].kind == "elevator"
    assert {t.name for t in kb.topics()} == {"architecture", "history", "research", "people"}
    robot = kb.robot("Cobot_1")
    assert (robot.kind, robot.location, robot.participants) == \
        ("companion", "Office-7412", ("Anna", "Carlos"))
    anna = kb.participants("Cobot_1")[0]
    assert anna.profile == {"name": "Anna", "age": "34", "origin": "Spain", "city": "Madrid"}
    tour = GuidedTour("T9", "Robotics_people", "Cobot_1", ("Anna",), "2011-12-18T08:00:00")
    kb.record_tour(tour)
    assert kb.tours("Cobot_1")[-1] == GuidedTour("T9", "Robotics_people", "Cobot_1",
                                                 ("Anna", "Carlos"), "2011-12-18T08:00:00")
    assert [r.id for r in kb.robots()] == ["Cobot_1"]
