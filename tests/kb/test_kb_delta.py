"""Deltas between two robots: round trip, nothing new is empty, malformed is refused."""
from __future__ import annotations

import pytest

from mrtm.kb import DeltaError, KnowledgeBase
from mrtm.semantic import GuidedTour, Participant


def _state(kb):
    return set(kb.engine.facts), set(kb.engine.asserted), len(kb.graph)


def test_round_trip_reproduces_knowledge_and_second_export_is_empty(example_kb):
    cobot2 = KnowledgeBase(robot="Cobot_2")
    assert cobot2.knowledge("Carlos") == frozenset()
    delta = example_kb.export_delta("Cobot_2")
    assert delta.startswith(b"MRTMD2 Cobot_1 Cobot_2 Cobot_1.") and len(delta) < 1000
    cobot2.import_delta(delta)
    for user in ("Anna", "Carlos"):
        assert cobot2.knowledge(user) == example_kb.knowledge(user) == {"Robotics_lab"}
        assert cobot2.participant(user).profile == example_kb.participant(user).profile
    assert [t.guide for t in cobot2.tours()] == ["Cobot_1"]
    assert cobot2.robot("Cobot_1").topics == {"research", "history"}
    assert example_kb.export_delta("Cobot_2") == b""          # nothing new
    assert cobot2.export_delta("Cobot_1") == b""              # nothing Cobot 1 lacks
    assert cobot2.import_delta(b"") == []


def test_a_new_tour_sends_only_that_tour_and_a_new_profile_once(example_kb):
    cobot2 = KnowledgeBase(robot="Cobot_2")
    cobot2.import_delta(example_kb.export_delta("Cobot_2"))
    example_kb.record_tour(GuidedTour("T2", "Robotics_people", "Cobot_1", ("Anna", "Carlos"),
                                      "2011-12-18T07:45:00"))
    small = example_kb.export_delta("Cobot_2")
    # the sender's own records name only their sequence (its origin is in the header)
    assert small.count(b"\n") == 3 and b"\nT =2 T2 Robotics_people Cobot_1" in small
    assert len(small) < 130
    cobot2.import_delta(small)
    example_kb.add_participant("Cobot_1", Participant("Dana", frozenset({"history"}),
                                                      frozenset({"Robotics_projects"}),
                                                      {"name": "Dana", "city": "Pittsburgh"}))
    with_profile = example_kb.export_delta("Cobot_2")
    assert b"F Dana gt:city" in with_profile
    # rule 1 made Dana a participant of Cobot 1's past tours: those go again as one
    # amendment each, Dana only
    assert b"=3 Robotics_tour Robotics_lab Cobot_1 2011-12-18T07:30:00 Dana\n" in with_profile
    assert b"=4 T2 Robotics_people Cobot_1 2011-12-18T07:45:00 Dana\n" in with_profile
    cobot2.import_delta(with_profile)
    assert example_kb.export_delta("Cobot_2") == b""
    for user in ("Anna", "Carlos", "Dana"):
        assert cobot2.knowledge(user) == example_kb.knowledge(user)
    assert cobot2.knowledge("Dana") == {"Robotics_projects", "Robotics_lab", "Robotics_people"}
    assert cobot2.participant("Dana").interests == {"history"}


@pytest.mark.parametrize("bad, line, text", [
    (b"HELLO Cobot_1 Cobot_2 c1\n", 1, "HELLO"),
    (b"MRTMD1 Cobot_1 Cobot_2\nT t1 c1 Cobot_1 - Anna\n", 1, "MRTMD2"),
    (b"MRTMD2 Cobot_1 Cobot_2 c1\nT c1=1 t1 c1 Cobot_1 2011-12-18T07:30:00 Anna\nX what\n", 3,
     "X what"),
    (b"MRTMD2 Cobot_1 Cobot_2 c1\nT c1=1 t1 c1 Cobot_1 yesterday Anna\n", 2, "yesterday"),
    (b"MRTMD2 Cobot_1 Cobot_2 c1\nT t1 c1 Cobot_1 - Anna\n", 2, "origin=sequence"),
    (b"MRTMD2 Cobot_1 Cobot_2 c1\nV c1=x\n", 2, "c1=x"),
    (b"MRTMD2 Cobot_1 Cobot_2 c1\nF Anna gt:age \"3\n", 2, "gt:age"),
    (b"MRTMD2 Cobot_1 Cobot_2 c1\nF Anna rdfs:subClassOf gt:User\n", 2, "schema"),
    (b"MRTMD2 Cobot_1 Cobot_9 c1\n\nT c1=1 t1 c1 Cobot_1 - Anna\n", 1, "Cobot_9"),
])
def test_malformed_delta_names_the_line_and_changes_nothing(bad, line, text):
    kb = KnowledgeBase(robot="Cobot_2")
    before = _state(kb)
    with pytest.raises(DeltaError) as info:
        kb.import_delta(bad)
    assert info.value.line == line
    assert f"line {line}" in str(info.value) and text in str(info.value)
    assert _state(kb) == before
