"""What returning visitors heard (mrtm.tour.history), and a guide's use of it: only
visitors with a return code are remembered, never longer than the retention, at most so
many, and an erasure takes it all."""
from mrtm.collab.status import PrivacyRequest, TourRecord
from mrtm.tour.history import ReturnHistory

R1, R2, NEW = "r-00000000000000a1", "r-00000000000000a2", "v-00000000000000b1"


def test_only_returning_visitors_are_kept_with_who_told_them_what():
    h = ReturnHistory(retention_s=100.0)
    h.heard([R1, NEW], "lab_intro", "cobot1", now=0.0)
    h.heard([R1], "lab_intro", "cobot2", now=1.0)          # heard again: the first teller
    h.heard([R1], "atrium", "cobot2", now=2.0)
    assert h.of(R1, now=3.0) == {"lab_intro": "cobot1", "atrium": "cobot2"}
    assert NEW not in h and h.of(NEW, now=3.0) == {} and len(h) == 1


def test_a_visitor_unheard_past_the_retention_is_gone_and_the_longest_unheard_go_first():
    h = ReturnHistory(retention_s=100.0, max_visitors=2)
    h.heard([R1], "a", "cobot1", now=0.0)
    h.heard([R2], "b", "cobot1", now=50.0)
    assert h.of(R1, now=100.0) == {"a": "cobot1"}          # on the retention's edge: kept
    assert h.of(R1, now=100.5) == {} and R2 in h            # past it: gone
    h.heard([R1], "c", "cobot1", now=101.0)
    h.heard(["r-00000000000000a3"], "d", "cobot1", now=102.0)
    assert R2 not in h and R1 in h and len(h) == 2          # the longest unheard went
    assert h.drop(R1) and not h.drop(R1) and R1 not in h


def test_a_guide_remembers_what_other_guides_told_and_an_erasure_forgets_it():
    from mrtm.semantic.concepts import Participant
    from mrtm.teambus import MemoryBus
    from test_visitor_data import _guide
    app, _ = _guide(MemoryBus(), "cobot1")
    item = sorted(app.context.contents)[0]
    app.on_record(TourRecord("cobot2", 7, 0, "Office-7001", "research", item, (R1, NEW)))
    app.on_record(TourRecord("cobot2", 8, 0, "Office-7001", "research", "gone_item", (R1,)))
    app.register(Participant(R1, frozenset({"research"})))
    assert app.heard_before[R1] == 1                     # the item no longer here is not
    assert item in app.kb.knowledge(R1)                  # what the planner reads
    app.register(Participant(NEW, frozenset({"research"})))
    assert NEW not in app.heard_before and item not in app.kb.knowledge(NEW)
    # erased on request: what they heard before goes too, and is not noted again
    answer = app.on_privacy(PrivacyRequest("forget", "op-1", "operator", R1))
    assert answer.held and R1 not in app.history
    app.on_record(TourRecord("cobot2", 9, 0, "Office-7001", "research", item, (R1,)))
    assert R1 not in app.history
