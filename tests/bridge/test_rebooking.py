"""Booked work survives its robot: Tank's MRTM books a CoBot, the CoBot dies, the booking
moves to another within one lease plus one call; a robot back from the dead drops what was
booked again elsewhere; without a free robot the booking waits, then is given up. Real
MRTMs over the in-memory team bus, real CoBot bookings (mrtm.behaviours.cobot)."""
from __future__ import annotations

import time

import pytest

from mrtm.behaviours.cobot import CobotBehaviours
from mrtm.bridge.config import parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.core.bookings import CANCELLED, GIVEN_UP, UNDER_WAY, WAITING
from mrtm.core.clock import WallClock
from mrtm.core.errors import NoProvider
from mrtm.core.scheduler import task_robot
from mrtm.paths import config_path
from mrtm.robot.building import Building
from mrtm.teambus import MemoryBus

BUS = "udpm://239.255.1.1:7000?ttl=0"
LEASE_S, PERIOD_S = 1.0, 0.2
BUILDING = Building.from_yaml(config_path("building.yaml"))


class Cobot:
    """A CoBot's bookings as its MRTM reaches them (the behaviours node, in-process); its
    availability is announced as the node's state would."""

    def __init__(self, robot: str):
        self.behaviours = CobotBehaviours(robot, BUILDING, WallClock(), "Elevator-1")
        self.mrtm = None
        b = self.behaviours
        self.table = {("Escort", "escort"): b.escort, ("Escort", "cancelTask"): b.cancel_task,
                      ("Navigation", "goto"): b.goto, ("Navigation", "cancelTask"):
                      b.cancel_task, ("TourGuide", "startTour"): b.start_tour}
        b.on_change = lambda: self.mrtm and self.mrtm.set_state(available=b.available())

    def __call__(self, m, args, deadline):
        result = self.table[(m.interface, m.name)](**args)
        self.behaviours.on_change()
        return result


@pytest.fixture
def team():
    bus = MemoryBus()
    made = []

    def make(robot, kind="companion"):
        cobot = Cobot(robot) if kind == "companion" else None
        providers = {i: cobot for i in ("Escort", "Navigation", "TourGuide")} if cobot else {}
        cfg = parse_config(dict(robot=robot, kind=kind, team_bus=BUS, lease_s=LEASE_S,
                                announce_period_s=PERIOD_S, ack_timeout_s=0.3,
                                providers={p: {"builtin": "directory"} for p in providers}),
                           f"{robot}.yaml")
        mrtm = Mrtm(cfg, bus.transport(), providers).start()
        if cobot:
            cobot.mrtm = mrtm
        made.append(mrtm)
        return mrtm, cobot

    yield make
    for m in made:
        m.stop()
        m.transport.close()


def _die(mrtm):
    """The robot stops dead: no leaving announce, nothing answered."""
    mrtm._stop.set()
    mrtm.keeper.stop()
    mrtm.rpc.close()
    mrtm.transport.close()


def _until(cond, timeout=10.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.01)
    return False


def _escort(tank, minutes=30):
    now = time.time()
    return tank.call("Escort", "escort", {"room": "Office-7412", "start": now,
                                          "end": now + minutes * 60}, caller="desk")["taskId"]


def _three(team):
    tank, _ = team("tank", "receptionist")
    (c1, b1), (c2, b2) = team("cobot1"), team("cobot2")
    assert tank.wait_for("Escort", 5, robot="cobot1") and tank.wait_for("Escort", 5,
                                                                        robot="cobot2")
    return tank, (c1, b1), (c2, b2)


def test_an_escort_booked_on_a_robot_that_dies_moves_to_another_within_a_lease_and_a_call(
        team):
    tank, (c1, b1), (c2, b2) = _three(team)
    task = _escort(tank)
    assert task_robot(task) == "cobot1"
    assert _until(lambda: tank.keeper.bookings.get(task).seen_allocated)
    died = time.monotonic()
    _die(c1)
    assert _until(lambda: tank.keeper.bookings.get(task).robot == "cobot2")
    took = time.monotonic() - died
    booking = tank.keeper.bookings.get(task)
    (moved,) = b2.behaviours.tasks()
    assert booking.task == moved.id and booking.state == UNDER_WAY
    assert (moved.kind, moved.place) == ("escort", "Office-7412") and booking.caller == "desk"
    assert booking.reason == "cobot1 was lost; re-booked on cobot2"
    print(f"re-booked {took:.2f} s after its robot died (lease {LEASE_S} s)")
    assert took <= LEASE_S + PERIOD_S + 0.5, took          # a lease plus one call
    assert task in tank.keeper.bookings.superseded(time.time())
    # the caller still cancels it by the id it was given
    assert tank.call("Escort", "cancelTask", {"taskId": task}) == {"status": 0}
    assert b2.behaviours.tasks() == [] and tank.keeper.bookings.get(task).state == CANCELLED


def test_a_dead_guides_tour_is_booked_again_on_the_next_guide_in_the_ring(team):
    """Where the exchange re-homes the dead guide's group (mrtm.collab.peers.successor),
    not on the free robot with the lowest id."""
    tank, (c1, b1), (c2, b2) = _three(team)
    c3, b3 = team("cobot3")
    assert tank.wait_for("TourGuide", 5, robot="cobot3")
    now = time.time()
    tours = [tank.call("TourGuide", "startTour", {"startPlace": "Elevator-7", "start": now,
                                                  "end": now + 1800, "language": "", "guide": ""})["taskId"]
             for _ in range(2)]
    assert [task_robot(t) for t in tours] == ["cobot1", "cobot2"]
    tank.call("Escort", "cancelTask", {"taskId": tours[0]})       # cobot1 is free again
    assert _until(lambda: tank.locator.candidates("TourGuide", "startTour", time.time())
                  == ["cobot1", "cobot3"])
    _die(c2)
    assert _until(lambda: tank.keeper.bookings.get(tours[1]).robot == "cobot3")
    (moved,) = b3.behaviours.tasks()
    assert moved.kind == "tour" and b1.behaviours.tasks() == []
    assert tank.keeper.bookings.get(tours[1]).reason == "cobot2 was lost; re-booked on cobot3"


def test_a_robot_that_comes_back_drops_the_booking_made_again_elsewhere(team):
    tank, (c1, b1), (c2, b2) = _three(team)
    task = _escort(tank)
    c1.announce_now = lambda: None           # cobot1 falls silent, but still listens
    assert _until(lambda: tank.keeper.bookings.get(task).robot == "cobot2")
    # Tank announces the superseded task; cobot1 hears it and cancels its own copy (its
    # keeper notes it dropped once the cancel returned: waited for, not raced)
    assert _until(lambda: b1.behaviours.tasks() == [] and task in c1.keeper._dropped)
    assert [t.kind for t in b2.behaviours.tasks()] == ["escort"]
    assert "cobot1:" in task


def test_without_a_free_robot_the_booking_waits_and_is_tried_again(team):
    tank, (c1, b1), (c2, b2) = _three(team)
    task = _escort(tank)
    other = _escort(tank)                    # cobot2 is booked in the same window
    assert task_robot(other) == "cobot2"
    _die(c1)
    assert _until(lambda: tank.keeper.bookings.get(task).state == WAITING)
    assert "no robot is free" in tank.keeper.bookings.get(task).reason
    tank.call("Escort", "cancelTask", {"taskId": other})   # cobot2 is free again
    assert _until(lambda: tank.keeper.bookings.get(task).robot == "cobot2")
    assert tank.keeper.bookings.get(task).state == UNDER_WAY


def test_a_booking_still_waiting_when_its_window_ends_is_given_up_with_a_reason(team):
    tank, (c1, b1), (c2, b2) = _three(team)
    now = time.time()
    task = tank.call("Escort", "escort", {"room": "Office-7412", "start": now,
                                          "end": now + 3.0})["taskId"]
    tank.call("Escort", "escort", {"room": "Office-7002", "start": now, "end": now + 60})
    _die(c1)
    assert _until(lambda: tank.keeper.bookings.get(task).state == GIVEN_UP, 6)
    assert tank.keeper.bookings.get(task).reason.startswith(
        "no robot was free before the window ended")


def test_a_booking_cancelled_while_its_robot_is_gone_is_not_booked_again(team):
    tank, (c1, b1), (c2, b2) = _three(team)
    task = _escort(tank)
    other = _escort(tank)                    # cobot2 is booked in the same window
    _die(c1)
    assert _until(lambda: tank.keeper.bookings.get(task).state == WAITING)
    with pytest.raises(NoProvider, match="cobot1"):
        tank.call("Escort", "cancelTask", {"taskId": task})
    assert tank.keeper.bookings.get(task).state == CANCELLED
    assert task in tank.keeper.bookings.superseded(time.time())     # cobot1, back, drops it
    tank.call("Escort", "cancelTask", {"taskId": other})
    time.sleep(3 * PERIOD_S)
    assert b2.behaviours.tasks() == []                    # not booked again
