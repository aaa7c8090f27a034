"""Bounded knowledge: compaction into summaries, a visitor returning, erasure, retention,
and a heap that the collector's freezing does not leak."""
from __future__ import annotations

import gc
import weakref

import pyparsing
import pytest

from mrtm.kb import KbError, KnowledgeBase, oracle
from mrtm.kb import heap
from mrtm.kb.vocab import DATA
from mrtm.semantic import GuidedTour, Participant
from swrl_sparql import PAPER_RULES


def _visitor(kb, pid, interests=("history",), **profile):
    kb.add(kb.profile_triples(Participant(pid, frozenset(interests), profile=profile)))


def _tell(kb, tid, content, people, hour, day=18):
    kb.record_tour(GuidedTour(tid, content, "r1", tuple(people),
                              f"2011-12-{day:02d}T{hour:02d}:00:00"))


def _closed(kb) -> bool:
    return kb.engine.facts == oracle.closure(kb.engine.asserted, PAPER_RULES)


@pytest.fixture
def day():
    """r1 told ann and bob C1, C2 in the morning, ann alone C3, and cy C4 in the afternoon."""
    kb = KnowledgeBase(robot="r1", origin="r1")
    _visitor(kb, "ann", name="Ann", city="Ghent")
    _visitor(kb, "bob")
    _visitor(kb, "cy")
    _tell(kb, "t1", "C1", ("ann", "bob"), 9)
    _tell(kb, "t2", "C2", ("ann", "bob"), 10)
    _tell(kb, "t3", "C3", ("ann",), 11)
    _tell(kb, "t4", "C4", ("cy",), 15)
    return kb


def test_old_tours_of_people_who_left_become_summaries(day):
    kb = day
    report = kb.compact(before="2011-12-18T12:00:00", present=())
    assert report["tours_removed"] == 3 and report["participants_summarised"] == 2
    assert [t.id for t in kb.tours()] == ["t4"]
    assert _closed(kb)
    assert not list(kb.engine.match(DATA.ann)) and not list(kb.engine.match(None, None, DATA.ann))
    # what they know, and who they are, still answer
    assert kb.knowledge("ann") == {"C1", "C2", "C3"} and kb.knowledge("bob") == {"C1", "C2"}
    assert kb.participant("ann").profile == {"name": "Ann", "city": "Ghent"}
    assert kb.participant("ann").interests == {"history"}
    rows = kb.query("SELECT ?c WHERE { :ann gt:hasKnowledge ?c } ORDER BY ?c")
    assert [kb.id_of(r[0]) for r in rows] == ["C1", "C2", "C3"]
    rows = kb.query("SELECT ?u WHERE { ?u gt:hasKnowledge :C1 } ORDER BY ?u")
    assert [kb.id_of(r[0]) for r in rows] == ["ann", "bob"]


def test_tours_of_people_still_here_or_shared_with_them_stay(day):
    kb = day
    report = kb.compact(before="2011-12-18T12:00:00", present=("bob",))
    # bob is here: t1 and t2 stay; ann shares them, so ann stays whole, t3 too
    assert report["tours_removed"] == 0 and report["participants_summarised"] == 0
    assert kb.knowledge("ann") == {"C1", "C2", "C3"}
    # a robot's group (hasParticipant) counts as present
    kb.add_participant("r2", "ann")
    assert kb.compact(before="2011-12-19T00:00:00")["participants_summarised"] == 1   # cy
    assert [t.id for t in kb.tours()] == ["t1", "t2", "t3"] and _closed(kb)


def test_a_returning_visitor_is_restored_with_what_they_knew(day):
    kb = day
    kb.compact(before="2011-12-18T12:00:00")
    _tell(kb, "t9", "C9", ("ann",), 9, day=25)           # ann is back a week later
    assert "ann" not in {kb.id_of(u) for u in kb.summaries.dormant}
    assert kb.knowledge("ann") == {"C1", "C2", "C3", "C9"}
    assert kb.participant("ann").profile["city"] == "Ghent"
    assert _closed(kb)
    # what she knew travels as her profile to a guide that never met her
    other = KnowledgeBase(robot="r2", origin="r2")
    other.import_delta(kb.export_delta("r2", ["ann"]))
    assert other.knowledge("ann") == {"C1", "C2", "C3", "C9"}


def test_summaries_past_retention_are_forgotten(day):
    kb = day
    kb.compact(before="2011-12-18T12:00:00")
    report = kb.compact(before="2011-12-20T00:00:00", forget_before="2011-12-18T10:30:00")
    assert report["summaries_forgotten"] == 1                 # bob, last seen at 10:00
    assert kb.knowledge("bob") == frozenset() and kb.knowledge("ann") == {"C1", "C2", "C3"}
    assert kb.knowledge("cy") == {"C4"}                        # summarised just now


def test_forget_participant_erases_everything_about_them(day):
    kb = day
    kb.export_delta("r2", ["ann", "bob"])
    kb.compact(before="2011-12-18T10:30:00", present=("bob", "cy"))
    assert kb.forget_participant("ann") > 0
    assert not [t for t in kb.graph if DATA.ann in (t[0], t[2])]
    assert kb.knowledge("ann") == frozenset() and "ann" not in str(kb.sent)
    assert [t.participants for t in kb.tours()] == [("bob",), ("bob",), (), ("cy",)]
    assert _closed(kb)
    assert b" ann" not in KnowledgeBase(robot="r3").export_delta("r3") + \
        kb.export_delta("r3", ["bob"])


def test_compaction_bounds_the_knowledge_base_over_many_days():
    kb = KnowledgeBase(robot="r1", origin="r1")
    sizes = []
    for d in range(1, 21):
        group = [f"v{d}_{i}" for i in range(5)]
        for pid in group:
            _visitor(kb, pid)
        for h in range(8, 18):
            _tell(kb, f"t{d}_{h}", f"C{h}", group, h, day=d)
        kb.compact(before=f"2011-12-{d:02d}T23:00:00", present=())
        sizes.append(len(kb.engine.facts))
    assert len(set(sizes[1:])) == 1                        # the same size every night
    assert len(kb.summaries) == 100 and kb.knowledge("v3_2") == {f"C{h}" for h in range(8, 18)}
    assert not kb.tours() and _closed(kb)


def test_compact_needs_a_date():
    with pytest.raises(KbError, match="before"):
        KnowledgeBase().compact(before="yesterday")


def test_a_knowledge_base_dropped_after_the_heap_was_frozen_is_freed():
    kb = KnowledgeBase(robot="r1")
    _visitor(kb, "ann")
    _tell(kb, "t1", "C1", ("ann",), 9)
    kb.import_delta(KnowledgeBase(robot="r2").export_delta("r1"))
    assert kb.query("SELECT ?t WHERE { ?t a gt:GuidedTour }")
    ref = weakref.ref(kb.engine)
    # matplotlib (imported by the evaluation tests) turns pyparsing's packrat cache on for
    # the whole process; rdflib parses SPARQL with pyparsing, and that cache keeps the
    # exceptions it re-raises, in cycles with their tracebacks that hold the query's
    # frames and this kb; frozen, they would outlive it. A guide never imports matplotlib.
    pyparsing.ParserElement.reset_cache()
    heap.settle()
    del kb
    gc.disable()
    try:
        assert ref() is None        # freed by reference counting: no cycle holds it
    finally:
        gc.enable()


def test_the_heap_is_settled_every_so_many_facts():
    kb = KnowledgeBase(robot="r1", freeze_every=50)
    _visitor(kb, "ann")
    for i in range(20):
        _tell(kb, f"t{i}", f"C{i}", ("ann",), 8 + i % 10)
    assert kb.heap.settles >= 2 and gc.get_freeze_count() > 0
    assert KnowledgeBase(freeze_every=None).heap.settles == 0
    with pytest.raises(ValueError):
        KnowledgeBase(freeze_every=0)


def test_compaction_frees_cycles_dropped_after_they_were_frozen():
    class Node:
        pass
    a, b = Node(), Node()
    a.other, b.other = b, a
    ref = weakref.ref(a)
    heap.settle()                      # frozen while alive ...
    del a, b
    gc.collect()
    assert ref() is not None           # ... so an ordinary collection does not see them
    kb = KnowledgeBase(robot="r1")
    kb.compact(before="2011-12-18T12:00:00")
    assert ref() is None
