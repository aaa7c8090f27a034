"""Exchange that costs what is new: version vectors per peer, each tour shipped to each
robot once whatever the paths, hasTourKnowledge still answered in SPARQL."""
from __future__ import annotations

import itertools
import random

import pytest

from mrtm.kb import GT, KnowledgeBase
from mrtm.kb.vocab import DATA
from mrtm.semantic import GuidedTour, Participant

ROBOTS = ("r1", "r2", "r3", "r4")


def _team(n=4):
    team = {}
    for r in ROBOTS[:n]:
        kb = KnowledgeBase(robot=r, origin=r)
        kb.add(kb.profile_triples(Participant(f"{r}_v", frozenset({"history"}))))
        team[r] = kb
    return team


def _tour(kb, robot, i):
    return kb.record_tour(GuidedTour(f"{robot}_t{i}", f"C{i % 7}", robot, (f"{robot}_v",),
                                     f"2011-12-18T08:{i % 60:02d}:00"))


def _records(delta: bytes) -> int:
    return delta.count(b"\nT ")


def _exchange(team, a, b, pull=True):
    """a sends to b, the way the simulation does (b's vector with the request) or with
    only what a has learnt from earlier deltas."""
    have = team[b].version_vector() if pull else None
    data = team[a].export_delta(b, peer_has=have)
    team[b].import_delta(data)
    return _records(data)


def test_every_tour_reaches_every_robot_once_whatever_the_paths():
    team = _team()
    rng = random.Random(3)
    told = shipped = 0
    for step in range(300):
        r = rng.choice(ROBOTS)
        _tour(team[r], r, step)
        told += 1
        a, b = rng.sample(ROBOTS, 2)
        shipped += _exchange(team, a, b)
    for a, b in itertools.permutations(ROBOTS, 2):      # settle: everyone meets everyone
        shipped += _exchange(team, a, b)
    assert shipped == told * (len(ROBOTS) - 1)
    tours = {t.id for t in team["r1"].tours()}
    assert len(tours) == told
    assert all({t.id for t in kb.tours()} == tours for kb in team.values())
    v = team["r1"].knowledge("r2_v")
    assert v and all(kb.knowledge("r2_v") == v for kb in team.values())


def test_without_the_vector_a_robot_skips_what_it_had_by_another_path():
    team = _team(3)
    for i in range(5):
        _tour(team["r1"], "r1", i)
    _exchange(team, "r1", "r2", pull=False)
    _exchange(team, "r1", "r3", pull=False)
    # r2 has not heard from r3: it ships r1's tours again, and r3 drops them unread
    data = team["r2"].export_delta("r3")
    assert _records(data) == 5
    new = team["r3"].import_delta(data)
    assert not [t for t in new if t[1] in (GT.hasTourParticipant, GT.hasContent)]
    assert len(team["r3"].tours()) == 5
    # once r3 has answered, r2 knows what r3 has: nothing travels
    team["r2"].import_delta(team["r3"].export_delta("r2"))
    assert team["r2"].export_delta("r3") == b""


def _growth_per_peer(tours: int) -> int:
    kb = _team(1)["r1"]
    for i in range(tours):
        _tour(kb, "r1", i)
    facts = len(kb.engine.facts)
    for p in range(20):
        assert _records(kb.export_delta(f"peer{p}")) == tours
    assert all(len(v) == 1 for v in kb.tours_log.peers.values())    # one vector entry
    return (len(kb.engine.facts) - facts) / 20, kb


def test_the_state_kept_per_peer_does_not_grow_with_tours():
    few, _ = _growth_per_peer(10)
    many, kb = _growth_per_peer(200)
    # a vector per peer, no fact per (peer, tour): the peer's type and the profile mark
    assert few == many <= 3
    assert not [t for t in kb.engine.match(None, GT.hasTourKnowledge, None)
                if t[0] != DATA.r1]
    # nothing new: nothing at all; k new tours: k records
    assert kb.export_delta("peer0") == b""
    for i in range(200, 203):
        _tour(kb, "r1", i)
    assert _records(kb.export_delta("peer0")) == 3


def test_has_tour_knowledge_is_answered_in_sparql_from_the_vectors():
    team = _team(2)
    for i in range(3):
        _tour(team["r1"], "r1", i)
    _exchange(team, "r1", "r2")
    _tour(team["r1"], "r1", 3)                           # not sent yet
    kb = team["r1"]
    rows = kb.query("SELECT ?t WHERE { :r2 gt:hasTourKnowledge ?t } ORDER BY ?t")
    assert [kb.id_of(r[0]) for r in rows] == ["r1_t0", "r1_t1", "r1_t2"]
    rows = kb.query("SELECT ?r WHERE { ?r gt:hasTourKnowledge :r1_t1 } ORDER BY ?r")
    assert [kb.id_of(r[0]) for r in rows] == ["r1", "r2"]
    assert kb.query("SELECT ?r WHERE { ?r gt:hasTourKnowledge :r1_t3 }") == [(DATA.r1,)]
    assert (DATA.r2, GT.hasTourKnowledge, DATA.r1_t0) in kb.graph
    # the receiver knows the sender has them too
    rows = team["r2"].query("SELECT ?t WHERE { :r1 gt:hasTourKnowledge ?t }")
    assert len(rows) == 3


def test_a_restarted_robot_starts_a_new_sequence_that_peers_accept():
    a, b = KnowledgeBase(robot="r1"), KnowledgeBase(robot="r2")
    a.record_tour(GuidedTour("t1", "C1", "r1", (), "2011-12-18T08:00:00"))
    b.import_delta(a.export_delta("r2"))
    again = KnowledgeBase(robot="r1")                      # the same robot, restarted
    assert again.tours_log.origin != a.tours_log.origin
    again.import_delta(b.export_delta("r1"))
    again.record_tour(GuidedTour("t2", "C2", "r1", (), "2011-12-18T09:00:00"))
    b.import_delta(again.export_delta("r2"))
    assert [t.id for t in b.tours()] == ["t1", "t2"]


def test_the_graph_is_a_read_only_view():
    kb = KnowledgeBase(robot="r1")
    with pytest.raises(Exception, match="read-only"):
        kb.graph.add((DATA.x, GT.hasInterest, GT.history))


def test_the_guides_context_counts_the_records_it_ships():
    from mrtm.tour.context import KbContext
    team = _team(2)
    a, b = KbContext(team["r1"]), KbContext(team["r2"])
    for i in range(4):
        _tour(team["r1"], "r1", i)
    b.import_("r1", a.export("r2", ("r1_v",)))
    assert a.records_sent == 4 and a.export("r2", ("r1_v",)) == b""
    # what r2 sends back names the vector it has: r1 learns r2 has its four tours
    _tour(team["r2"], "r2", 0)
    a.import_("r2", b.export("r1", ("r2_v",)))
    assert b.records_sent == 1 and a.export("r2", ()) == b""


def test_a_delta_can_be_kept_small_the_rest_goes_next_time():
    team = _team(3)
    for r in ("r1", "r2"):
        for i in range(60):
            _tour(team[r], r, i)
    _exchange(team, "r2", "r1")                      # r1 now holds 120 tours of two origins
    newcomer, got = team["r3"], 0
    sizes = []
    while True:
        data = team["r1"].export_delta("r3", max_bytes=2000)
        if not data:
            break
        sizes.append(len(data))
        got += _records(data)
        newcomer.import_delta(data)
    assert got == 120 and len(sizes) == 3 and max(sizes) < 2000 + 500
    assert {t.id for t in newcomer.tours()} == {t.id for t in team["r1"].tours()}
    assert newcomer.version_vector() == team["r1"].version_vector()
