import threading
import time

import pytest

from mrtm.core.clock import ManualClock, ScaledClock
from mrtm.core.errors import UnknownPlace
from mrtm.robot.building import load
from mrtm.robot.escort import Escort, Outcome, Phase
from mrtm.robot.sim import SimRobot

BUILDING = load()
START = "Office-3001"
ROOM = "Office-7412"
TO_LIFT = BUILDING.distance(START, "Elevator-7")
LEAD = BUILDING.distance("Elevator-7", ROOM)


def setup(speed=1.0, timeout=100.0):
    clock = ManualClock(0.0)
    r = SimRobot(BUILDING, clock, START, speed)
    said = []
    return Escort(r, ROOM, timeout, said.append), r, clock, said


def test_meets_at_the_elevator_of_the_rooms_floor_then_leads_to_the_room():
    e, r, clock, said = setup(speed=2.0)
    phases = []
    clock.call_at(TO_LIFT / 2.0 - 1.0, lambda: phases.append(e.phase))
    clock.call_at(TO_LIFT / 2.0 + 3.0, lambda: phases.append(e.phase))
    clock.call_at(TO_LIFT / 2.0 + 10.0, e.visitor_arrived)
    clock.call_at(TO_LIFT / 2.0 + 11.0, lambda: phases.append(e.phase))
    result = e.run()
    assert e.meeting_place == "Elevator-7"
    assert phases == [Phase.TO_MEETING, Phase.WAITING, Phase.LEADING]
    assert result.outcome is Outcome.DELIVERED and result.waited_s == pytest.approx(10.0)
    assert result.finished_at == pytest.approx((TO_LIFT + LEAD) / 2.0 + 10.0)
    assert r.pose().place == ROOM and e.phase is Phase.DONE
    assert len(said) == 3 and "Elevator-7" in said[0]


def test_visitor_already_waiting_means_no_wait():
    e, r, clock, _ = setup()
    e.visitor_arrived()
    result = e.run()
    assert result.outcome is Outcome.DELIVERED and result.waited_s == 0.0
    assert result.finished_at == pytest.approx(TO_LIFT + LEAD)


def test_nobody_comes_before_the_timeout():
    e, r, clock, said = setup(timeout=30.0)
    result = e.run()
    assert result.outcome is Outcome.NO_VISITOR and result.waited_s == pytest.approx(30.0)
    assert r.pose().place == "Elevator-7" and "Nobody" in said[-1]


@pytest.mark.parametrize("when", [TO_LIFT / 2, TO_LIFT + 5.0, TO_LIFT + 20.0 + LEAD / 2])
def test_cancel_in_every_phase(when):
    e, r, clock, _ = setup()
    clock.call_at(TO_LIFT + 20.0, e.visitor_arrived)
    clock.call_at(when, e.cancel)
    result = e.run()
    assert result.outcome is Outcome.CANCELLED and result.finished_at == pytest.approx(when)
    assert not r.pose().moving


def test_cancel_before_run():
    e, r, clock, _ = setup()
    e.cancel()
    assert e.run().outcome is Outcome.CANCELLED and clock.now() == 0.0


def test_unknown_room():
    with pytest.raises(UnknownPlace):
        Escort(SimRobot(BUILDING, ManualClock(), START), "Office-9999")


def test_threads_and_a_fast_clock():
    clock = ScaledClock(scale=1000.0)
    r = SimRobot(BUILDING, clock, START, 1.0)
    e = Escort(r, ROOM, wait_timeout_s=3600.0)
    out = []
    t = threading.Thread(target=lambda: out.append(e.run()))
    t.start()
    deadline = time.monotonic() + 5.0
    while e.phase is not Phase.WAITING and time.monotonic() < deadline:
        time.sleep(0.005)
    assert e.phase is Phase.WAITING
    e.visitor_arrived()
    t.join(5.0)
    assert out[0].outcome is Outcome.DELIVERED and r.pose().place == ROOM
