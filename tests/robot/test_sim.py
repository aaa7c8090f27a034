import threading
import time

import pytest
from hypothesis import given, settings, strategies as st

from mrtm.core.clock import ManualClock, ScaledClock
from mrtm.core.errors import UnknownPlace
from mrtm.robot.building import load
from mrtm.robot.sim import SimRobot

BUILDING = load()
PLACES = [p.id for p in BUILDING.places()]


def robot(place="Office-3001", speed=2.0, start=1000.0):
    clock = ManualClock(start)
    return SimRobot(BUILDING, clock, place, speed), clock


def test_idle_pose():
    r, _ = robot()
    p = r.pose()
    assert (p.place, p.floor, p.moving) == ("Office-3001", 3, False)
    assert (p.x, p.y) == (BUILDING.place("Office-3001").x, BUILDING.place("Office-3001").y)
    assert r.arrival_time is None


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(PLACES), st.sampled_from(PLACES), st.floats(0.2, 5.0))
def test_travel_time_is_distance_over_speed(start, goal, speed):
    r, clock = robot(start, speed)
    assert r.travel(goal) is True
    assert clock.now() - 1000.0 == pytest.approx(BUILDING.distance(start, goal) / speed)
    p = r.pose()
    assert p.place == goal and not p.moving and p.floor == BUILDING.place(goal).floor


def test_pose_during_travel_follows_the_route():
    r, clock = robot("Elevator-7", speed=1.0)
    arrival = r.go_to("Hall-7-2")                      # 16 m straight along x
    assert arrival == pytest.approx(1016.0)
    clock.advance(3.0)
    p = r.pose()
    assert p.moving and p.x == pytest.approx(3.0) and p.y == 0.0 and p.place == "Elevator-7"
    clock.advance(6.0)
    p = r.pose()
    assert p.x == pytest.approx(9.0) and p.place == "Hall-7-1"
    clock.advance(100.0)
    assert not r.pose().moving and r.pose().place == "Hall-7-2"


def test_floor_changes_with_the_elevator():
    r, clock = robot("Elevator-3", speed=1.0)
    r.go_to("Elevator-7")                              # ride costs 10 + 4 * 4 = 26
    clock.advance(5.0)
    assert r.pose().floor == 3
    clock.advance(20.0)
    assert r.pose().floor == 7
    clock.advance(1.0)
    assert r.pose() == r.pose(clock.now()) and r.pose().place == "Elevator-7"


def test_stop_freezes_and_the_next_trip_starts_from_there():
    r, clock = robot("Elevator-7", speed=1.0)
    r.go_to("Hall-7-2")
    clock.advance(5.0)
    p = r.stop()
    assert not p.moving and p.x == pytest.approx(5.0)
    clock.advance(50.0)
    assert r.pose().x == pytest.approx(5.0)
    t0 = clock.now()
    assert r.travel("Elevator-7")                      # back 5 m
    assert clock.now() - t0 == pytest.approx(5.0)
    r.go_to("Hall-7-2")
    clock.advance(10.0)
    r.stop()
    t0 = clock.now()
    assert r.travel("Hall-7-2")                        # 6 m on from x = 10
    assert clock.now() - t0 == pytest.approx(6.0)


def test_stop_during_a_blocking_travel_returns_false():
    r, clock = robot("Elevator-7", speed=1.0)
    clock.call_at(1004.0, r.stop)
    assert r.travel("Office-7412") is False
    assert clock.now() == pytest.approx(1004.0) and not r.pose().moving


def test_a_new_trip_replaces_the_one_under_way():
    r, clock = robot("Elevator-7", speed=1.0)
    clock.call_at(1002.0, lambda: r.go_to("Office-7001"))
    assert r.travel("Office-7412") is False
    assert r.wait_arrival() is True
    assert r.pose().place == "Office-7001"


def test_unknown_place_and_bad_speed():
    r, _ = robot()
    with pytest.raises(UnknownPlace):
        r.go_to("Office-9999")
    with pytest.raises(ValueError):
        SimRobot(BUILDING, ManualClock(), "Office-3001", 0.0)


def test_time_scale_makes_simulated_time_faster_than_real_time():
    real = [0.0]
    clock = ScaledClock(scale=20.0, start=0.0, real=lambda: real[0])
    r = SimRobot(BUILDING, clock, "Elevator-7", 1.0)
    r.go_to("Hall-7-2")                                # 16 simulated seconds
    real[0] = 0.4                                      # = 8 simulated seconds
    assert r.pose().x == pytest.approx(8.0) and r.pose().moving
    real[0] = 0.8
    assert not r.pose().moving


def test_blocking_travel_in_real_time_with_a_fast_clock():
    clock = ScaledClock(scale=500.0)
    r = SimRobot(BUILDING, clock, "Office-3001", 1.0)
    d = BUILDING.distance("Office-3001", "Office-7412")          # ~ 70 m = 0.14 s real
    poses = []
    sampler = threading.Thread(target=lambda: [poses.append(r.pose()) or time.sleep(0.01)
                                               for _ in range(5)])
    t0 = time.monotonic()
    sampler.start()
    assert r.travel("Office-7412")
    elapsed = time.monotonic() - t0
    sampler.join()
    assert d / 500.0 * 0.9 <= elapsed < d / 500.0 + 1.0
    assert any(p.moving for p in poses)
