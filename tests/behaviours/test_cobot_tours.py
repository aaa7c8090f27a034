"""What a CoBot's behaviours say of a tour a visitor is handed to (TourGuide.registerVisitor):
booked or under way, over (and how), not a tour, not theirs; and where to meet it."""
import pytest

from mrtm.behaviours.cobot import HOLDING, CobotBehaviours
from mrtm.core.clock import ManualClock
from mrtm.core.errors import UnknownTask
from mrtm.paths import config_path
from mrtm.robot.building import Building


@pytest.fixture
def cobot():
    clock = ManualClock(1_000_000.0)
    return CobotBehaviours("cobot1", Building.from_yaml(config_path("building.yaml")), clock,
                           "Elevator-1")


def test_a_tour_is_there_until_it_is_over(cobot):
    now = cobot.clock.now()
    tour = cobot.start_tour("Elevator-1", now, now + 60)["taskId"]
    assert cobot.tour(tour).kind == "tour"
    escort = cobot.escort("Office-7002", now + 100, now + 200)["taskId"]
    with pytest.raises(UnknownTask, match=f"task {escort} is an escort, not a tour"):
        cobot.tour(escort)
    with pytest.raises(UnknownTask, match="cobot1 has no task 'cobot1:x-1'"):
        cobot.tour("cobot1:x-1")
    cobot.cancel_task(tour)
    with pytest.raises(UnknownTask, match=rf"the tour {tour} is over \(it was cancelled\)"):
        cobot.tour(tour)
    later = cobot.start_tour("Elevator-1", now, now + 60)["taskId"]
    cobot.clock.advance(61)
    cobot.history += [(t, "expired", "window over") for t in cobot.scheduler.prune(
        cobot.clock.now())]                     # as the runner prunes what has ended
    with pytest.raises(UnknownTask, match=r"is over \(its window is over\)"):
        cobot.tour(later)


def test_a_visitor_meets_the_tour_at_its_place_until_the_group_left(cobot):
    now = cobot.clock.now()
    task = cobot.tour(cobot.start_tour("Elevator-3", now, now + 600)["taskId"])
    assert cobot.meeting_place(task, "Office-7002") == "Elevator-3"
    cobot._enter(task, HOLDING)                # the guide is there: the tour holds it
    assert cobot.meeting_place(task, "Office-7002") == "Office-7002"
