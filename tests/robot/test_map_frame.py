"""The building in ROS's map frame: z per floor, goals to places and back, the sim's
height in an elevator; and what a CoBot's task under way lets its own tour guide do."""
import time

import pytest

from mrtm.behaviours.cobot import BUSY, GO, HOLDING, TRAVELLING, WAIT, CobotBehaviours, \
    drive_verdict
from mrtm.core.clock import ManualClock, ScaledClock
from mrtm.core.errors import ConfigError, UnknownPlace
from mrtm.robot.building import Building, generate, load
from mrtm.robot.sim import SimRobot

BUILDING = load()


def test_each_floor_lies_at_its_own_height_and_a_pose_names_its_place():
    assert BUILDING.floor_height_m == 4.0
    assert BUILDING.xyz("Elevator-1") == (0.0, 0.0, 0.0)
    assert BUILDING.xyz("Office-7412") == (44.0, -2.0, 24.0)
    for place in ("Office-3001", "Hall-9-5", "Elevator-7"):
        assert BUILDING.place_at(*BUILDING.xyz(place)).id == place
    assert BUILDING.nearest(7.0, 3.0, 8.3).id == "Office-3001"
    assert BUILDING.floor_at(17.0) == 5
    with pytest.raises(UnknownPlace, match=r"no place .* at \(3, 2, 8\).*nearest"):
        BUILDING.place_at(3.0, 2.0, 8.0)
    with pytest.raises(UnknownPlace, match="floor 12"):
        BUILDING.nearest(0.0, 0.0, 44.0)


def test_the_floor_height_comes_from_the_yaml():
    data = dict(generate(floors=2), floor_height_m=3.0)
    assert Building.from_dict(data).xyz("Elevator-2")[2] == 3.0
    with pytest.raises(ConfigError, match="floor_height_m must be positive"):
        Building.from_dict(dict(data, floor_height_m=0))


def test_the_simulated_base_rises_between_floors_in_the_elevator():
    clock = ManualClock(0.0)
    r = SimRobot(BUILDING, clock, "Elevator-1", 1.0)
    r.go_to("Elevator-3")                     # a ride of 10 + 2 * 4 metres-equivalent
    clock.advance(9.0)
    assert r.pose().z == pytest.approx(4.0) and r.pose().x == 0.0
    clock.advance(9.0)
    assert r.pose().z == 8.0 and r.pose().floor == 3


@pytest.mark.parametrize("kind, phase, verdict", [
    ("", "", GO), ("tour", HOLDING, GO), ("tour", TRAVELLING, WAIT),
    ("escort", "waiting", BUSY), ("escort", "leading", BUSY), ("goto", TRAVELLING, BUSY)])
def test_what_the_robots_own_guide_may_do_while_a_task_is_under_way(kind, phase, verdict):
    assert drive_verdict(kind, phase) == verdict


def test_a_tour_is_travelling_then_holding_its_guide_then_idle():
    clock = ScaledClock(100.0)                 # 16 m to Hall-1-2, then a 100 s window
    cobot = CobotBehaviours("cobot1", BUILDING, clock, "Elevator-1")
    seen = []
    cobot.on_change = lambda: seen.append(cobot.activity())
    cobot.start()
    try:
        now = clock.now()
        task = cobot.start_tour("Hall-1-2", now, now + 100.0)["taskId"]
        end = time.monotonic() + 10
        while (task, "tour", HOLDING) not in seen or cobot.activity()[0]:
            assert time.monotonic() < end, seen
            time.sleep(0.05)
        phases = [p for t, _, p in seen if t == task]
        assert phases[0] == TRAVELLING and phases[-1] == HOLDING
        assert cobot.pose().place == "Hall-1-2" and seen[-1] == ("", "", "")
    finally:
        cobot.stop()
