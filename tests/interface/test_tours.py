"""The tours given and the visitors' pictures as the interface keeps them from the guides'
records, on the in-memory bus: what it asks the guides for, what it keeps, what the page
gets."""
import time

from mrtm.collab.status import GuideStatus, Member, Picture, RecordWant, TourRecord
from mrtm.interface.state import TeamView
from mrtm.interface.tours import ASK_EVERY_S, ToursView
from mrtm.teambus import MemoryBus
from mrtm.wire.listeners import GuideLink, TeamListener
from mrtm.visitor_profile import avatar

ANNA = Member("v-0000000a", "Anna", interests=("research",), picture="k-anna",
              language="es")
BOB = Member("v-0000000b", "", interests=("people",), consent=False)


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def _record(seq, members=(ANNA.id,), robot="cobot1"):
    return TourRecord(robot, seq, 1_700_000_000_000_000 + seq * 10_000_000, "Office-7001",
                      "research", f"item{seq}", members)


def test_it_asks_a_guide_for_what_it_missed_and_any_guide_for_pictures():
    clock = Clock()
    tours = ToursView("interface", clock)
    status = {"cobot1": GuideStatus("cobot1", told=3, group=(ANNA, BOB))}
    # started late: every record of cobot1 and Anna's picture
    assert tours.wants(status) == [RecordWant("interface", "cobot1", 0),
                                   RecordWant("interface", pictures=("k-anna",))]
    assert tours.wants(status) == []                          # asked: not again at once
    for seq in (1, 2, 3):
        tours.on_record(_record(seq))
    tours.on_record(Picture("cobot1", "k-anna", avatar("x", "Anna")), {"k-anna": "cobot1"})
    clock.t += ASK_EVERY_S
    assert tours.wants(status) == []                          # nothing missing now
    status["cobot1"] = GuideStatus("cobot1", told=5, group=(ANNA, BOB))
    assert tours.wants(status) == [RecordWant("interface", "cobot1", 3)]
    assert [r.seq for r in tours.records()] == [3, 2, 1]      # the latest told first
    # a picture nobody shown names is not kept, nor one from a guide other than the one
    # whose status names it; and one no longer named goes
    tours.on_record(Picture("cobot2", "k-other", avatar("y")), {"k-anna": "cobot1"})
    assert tours.picture("k-other") is None and tours.picture("k-anna")
    elsewhere = ToursView("interface", clock)
    elsewhere.on_record(Picture("cobot2", "k-anna", avatar("y")), {"k-anna": "cobot1"})
    assert elsewhere.picture("k-anna") is None
    tours.wants({"cobot1": GuideStatus("cobot1", told=5, group=(BOB,))})
    assert tours.picture("k-anna") is None


def test_the_page_gets_the_tours_with_who_heard_them_and_each_members_picture():
    bus = MemoryBus()
    listener = TeamListener(bus.transport(), status=True)
    view = TeamView(listener, tours=ToursView("interface"))
    GuideLink(bus.transport(), "cobot1").publish(
        GuideStatus("cobot1", told=2, group=(ANNA, BOB), tour="cobot1:ab12cd-1"))
    end = time.monotonic() + 2
    while "cobot1" not in listener.statuses() and time.monotonic() < end:
        time.sleep(0.01)
    view.tours.on_record(_record(1, (ANNA.id, BOB.id)))
    view.tours.on_record(_record(2))
    view.tours.on_record(Picture("cobot1", "k-anna", avatar("x", "Anna")), {"k-anna": "cobot1"})
    snap = view.snapshot()
    assert [t["content"] for t in snap["tours"]] == ["item2", "item1"]
    first = snap["tours"][1]
    assert first["time"] == "2023-11-14T22:13:30Z" and first["place"] == "Office-7001"
    assert first["heard_by"] == [{"id": ANNA.id, "name": "Anna"}, {"id": BOB.id, "name": ""}]
    guide = snap["robots"][0]["guide"]
    assert guide["tour"] == "cobot1:ab12cd-1"
    anna, bob = guide["group"]
    assert anna["picture"] == "/api/picture?key=k-anna" and bob["picture"] == ""
    assert anna["heard"] == ["item1", "item2"] and bob["heard"] == ["item1"]
    assert anna["language"] == "es" and bob["language"] == ""      # the page shows it
