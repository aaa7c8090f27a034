"""The booking keeper on its own (mrtm.bridge.keeper), round by round on a manual clock,
around a stand-in MRTM that records what the keeper asks of it: when the table goes out
and what it says, what a booking made again asks for, and what a robot back from the dead
is told to drop. The bridge's tests drive the keeper through real MRTMs; these pin each
answer of the keeper itself."""
import logging
from types import SimpleNamespace

import pytest

from mrtm import catalogue
from mrtm.bridge.keeper import REPUBLISH_S, BookingKeeper
from mrtm.core.bookings import UNDER_WAY, WAITING
from mrtm.core.clock import ManualClock
from mrtm.core.errors import NoProvider, Timeout, UnknownTask
from mrtm.core.registry import Announce, Position
from mrtm.teambus import channels
from mrtm.wire import collab_codec

TOUR = catalogue.method("TourGuide", "startTour")
ARGS = {"startPlace": "Elevator-1", "start": 100.0, "end": 4000.0, "language": "",
        "guide": "cobot1"}


class StandIn:
    """What the keeper uses of an MRTM: its config, id, clock, registry, transport,
    providers, local run and calls; each use recorded."""

    def __init__(self, lease_s=6.0, providers=("Escort",)):
        self.config = SimpleNamespace(lease_s=lease_s)
        self.me = "tank"
        self.clock = ManualClock(50.0)
        self.live: dict[str, Announce] = {}
        self.registry = SimpleNamespace(entries=lambda now: [
            SimpleNamespace(robot_id=r, announce=a) for r, a in sorted(self.live.items())])
        self.sent: list[tuple[str, bytes]] = []
        self.transport = SimpleNamespace(publish=lambda ch, data: self.sent.append((ch, data)))
        self.providers = dict.fromkeys(providers)
        self.announced = 0
        self.calls: list[tuple] = []
        self.answer = lambda args: {"taskId": "cobot2:b-1", "meetPlace": "Elevator-1"}
        self.local: list[tuple] = []
        self.local_error = None

    def announce_soon(self):
        self.announced += 1

    def call(self, interface, method, args, keep=True, after=None):
        self.calls.append((interface, method, dict(args), keep, after))
        return self.answer(args)

    def _run_local(self, m, args, deadline):
        self.local.append((m.qualname, dict(args), deadline))
        if self.local_error is not None:
            raise self.local_error

    def announce(self, robot, available=True, superseded=()):
        self.live[robot] = Announce(robot, "companion", frozenset({"TourGuide"}), available,
                                    Position(), 1, 6.0, superseded=tuple(superseded))


def _keeper(**kw):
    m = StandIn(**kw)
    return m, BookingKeeper(m)


def _tables(m):
    return [collab_codec.decode_bookings(data) for ch, data in m.sent
            if ch == channels.BOOKINGS]


def test_a_round_is_a_tenth_of_the_lease_at_most_a_quarter_second_on_a_daemon_thread():
    assert BookingKeeper(StandIn(lease_s=1.0)).period == pytest.approx(0.1)
    assert BookingKeeper(StandIn(lease_s=6.0)).period == 0.25
    assert BookingKeeper(StandIn(), period=0.05).period == 0.05
    k = BookingKeeper(StandIn())
    assert k._thread.daemon is True and k._thread.name == "bookings-tank"
    assert k.on_change is None


def test_a_booking_made_is_stamped_announced_and_heard_of():
    m, k = _keeper()
    heard = []
    k.on_change = heard.append
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")
    b = k.bookings.get("cobot1:a-1")
    assert (b.changed, b.caller, b.start, b.end) == (50.0, "", 100.0, 4000.0)
    assert heard == [b] and m.announced == 1


def test_the_table_goes_out_at_a_change_then_every_republish_period_only():
    m, k = _keeper()
    m.clock = ManualClock(0.5)
    k.tick()                                   # nothing held: nothing sent
    assert m.sent == []
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")
    m.announce("cobot1", available=False)
    k.tick()
    (holder, utime, rows), = _tables(m)
    assert (holder, utime) == ("tank", int(0.5 * 1e6))
    assert [(r["task"], r["robot"], r["state"]) for r in rows] == [
        ("cobot1:a-1", "cobot1", UNDER_WAY)]
    m.sent.clear()
    m.clock = ManualClock(0.5 + REPUBLISH_S - 0.01)
    k.tick()
    assert m.sent == []                        # within the period: not again
    m.clock = ManualClock(0.5 + REPUBLISH_S)
    k.tick()
    assert len(_tables(m)) == 1                # on the period exactly
    m.clock = ManualClock(1000.5)              # a stamp in microseconds
    k.publish()
    assert _tables(m)[-1][1] == 1_000_500_000


def test_a_newcomer_gets_the_table_at_the_next_round():
    m, k = _keeper()
    m.clock = ManualClock(0.5)
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")
    m.announce("cobot1", available=False)
    k.tick()
    m.sent.clear()
    k.publish_soon()
    k.tick()
    assert len(_tables(m)) == 1


def test_a_robot_seen_allocated_then_free_is_done_with_its_booking():
    m, k = _keeper()
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")
    m.announce("cobot1", available=False)
    k.tick()
    m.announce("cobot1", available=True)
    k.tick()
    assert k.bookings.get("cobot1:a-1").state == "done"


def test_a_dead_guides_tour_is_booked_again_naming_no_guide_after_it_and_kept_by_none():
    m, k = _keeper()
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")
    m.clock = ManualClock(200.0)
    k.tick()                                   # cobot1 is in no registry: gone
    (iface, method, args, keep, after), = m.calls
    assert (iface, method, keep, after) == ("TourGuide", "startTour", False, "cobot1")
    assert args["guide"] == "" and args["start"] == 200.0 and args["end"] == 4000.0
    b = k.bookings.get("cobot1:a-1")
    assert (b.task, b.robot, b.state) == ("cobot2:b-1", "cobot2", UNDER_WAY)


def test_a_booking_that_cannot_be_made_again_waits_saying_why():
    m, k = _keeper()
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")

    def refuse(args):
        raise NoProvider("no robot available for TourGuide.startTour")
    m.answer = refuse
    m.clock = ManualClock(55.0)
    k.tick()
    b = k.bookings.get("cobot1:a-1")
    assert (b.state, b.reason, b.changed) == (WAITING, "no robot is free (NoProvider: no "
                                              "robot available for TourGuide.startTour)", 55.0)

    def silent(args):
        raise Timeout("cobot2 did not answer")
    m.answer = silent
    m.clock = ManualClock(60.0)
    k.tick()
    b = k.bookings.get("cobot1:a-1")
    assert (b.state, b.reason, b.changed) == (
        WAITING, "no answer from the robot asked (cobot2 did not answer)", 60.0)


def test_a_task_made_again_on_no_robot_is_shown_as_such():
    m, k = _keeper()
    k.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")
    m.answer = lambda args: {"taskId": "odd", "meetPlace": "Elevator-1"}
    k.tick()
    assert k.bookings.get("cobot1:a-1").robot == "?"


def test_a_robot_back_drops_only_its_own_tasks_booked_again_elsewhere_once():
    m, k = _keeper()
    m.me = "cobot1"
    m.announce("tank", superseded=("cobot1:a-1", "cobot3:c-1"))
    k.tick()
    assert m.local == [("Escort.cancelTask", {"taskId": "cobot1:a-1"}, 50.0 + 2.0)]
    k.tick()
    assert len(m.local) == 1                   # dropped once


def test_a_drop_that_fails_is_tried_again_and_an_unknown_task_counts_as_dropped():
    m, k = _keeper()
    m.me = "cobot1"
    m.local_error = NoProvider("behaviours down")
    m.announce("tank", superseded=("cobot1:a-1",))
    k.tick()
    k.tick()
    assert len(m.local) == 2                   # not dropped yet: asked again
    m.local_error = UnknownTask("no such task")
    k.tick()
    k.tick()
    assert len(m.local) == 3


def test_stop_joins_only_a_thread_that_runs(caplog):
    m, k = _keeper()
    k.stop()                                   # never started: nothing to join
    m2, k2 = _keeper()
    k2.period = 0.01
    k2.start()
    k2.stop()
    assert not k2._thread.is_alive()
    with caplog.at_level(logging.ERROR):
        m3, k3 = _keeper()
        k3.made(TOUR, ARGS, {"taskId": "cobot1:a-1"}, "cobot1")   # no listener: no fault
    assert "booking listener" not in caplog.text
