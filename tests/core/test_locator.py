import pytest
from hypothesis import given, strategies as st

from mrtm import catalogue
from mrtm.core.errors import (CatalogueMismatch, NoProvider, Timeout, UnknownInterface,
                              UnknownMethod, UnknownTask)
from mrtm.core.locator import CallPlan, Locator, is_booking, task_argument
from announces import announce, registry
from mrtm.core.registry import Announce, Position
from mrtm.wire import codec
from mrtm.core.scheduler import Scheduler

COBOT = ("Escort", "Navigation", "TourGuide", "Speech")


def team(*robots, now=0.0):
    """robots: (id, provides, available)"""
    reg = registry()
    for seq, (rid, provides, available) in enumerate(robots):
        reg.update(announce(rid, "cobot", provides, available, Position(), seq, 5.0), now)
    return reg


def test_booking_and_task_methods_come_from_the_catalogue():
    assert {m.qualname for m in catalogue.methods() if is_booking(m)} == \
        {"Escort.escort", "Navigation.goto", "TourGuide.startTour"}
    assert {m.qualname for m in catalogue.methods() if m.each} == {"TourGuide.quote"}
    assert {m.qualname for m in catalogue.methods() if task_argument(m)} == \
        {"Escort.cancelTask", "Navigation.cancelTask", "TourGuide.registerVisitor"}


def test_local_first_then_others_by_id():
    reg = team(("cobot2", COBOT, True), ("tank", ("Speech",), True), ("cobot1", COBOT, True))
    loc = Locator(reg, "tank", {"Speech"})
    assert loc.candidates("Speech", "say", 1.0) == ["tank", "cobot1", "cobot2"]
    assert loc.candidates("Escort", "escort", 1.0) == ["cobot1", "cobot2"]
    loc2 = Locator(reg, "cobot2", COBOT)
    assert loc2.candidates("Escort", "escort", 1.0) == ["cobot2", "cobot1"]


def test_allocated_robots_are_last_for_plain_calls_and_excluded_for_bookings():
    reg = team(("cobot1", COBOT, False), ("cobot2", COBOT, True), ("cobot3", COBOT, True))
    loc = Locator(reg, "tank", {"Speech"})
    assert loc.candidates("Speech", "say", 1.0) == ["tank", "cobot2", "cobot3", "cobot1"]
    assert loc.candidates("Navigation", "goto", 1.0) == ["cobot2", "cobot3"]
    busy_local = Locator(reg, "cobot1", COBOT, local_available=lambda now: False)
    assert busy_local.candidates("Escort", "escort", 1.0) == ["cobot2", "cobot3"]
    assert busy_local.candidates("Speech", "say", 1.0)[0] == "cobot1"


def test_a_call_naming_a_language_goes_only_to_robots_that_speak_it():
    """A tour for a Spanish-speaking group is booked with a guide that speaks Spanish, even
    when another is free first; none speaking it is a NoProvider saying so."""
    reg = registry()
    for seq, (rid, langs) in enumerate((("cobot1", ("en",)), ("cobot2", ("en", "es")),
                                        ("tank", ("en", "es", "fr")))):
        reg.update(announce(rid, "cobot", COBOT if rid != "tank" else ("Speech",), True,
                            Position(), seq, 5.0, languages=langs), 0.0)
    loc = Locator(reg, "tank", {"Speech"}, local_languages=("en", "es", "fr"))
    window = {"startPlace": "Elevator-1", "start": 1.0, "end": 2.0}
    assert loc.candidates("TourGuide", "startTour", 1.0, {**window, "language": ""}) == \
        ["cobot1", "cobot2"]
    assert loc.candidates("TourGuide", "startTour", 1.0, {**window, "language": "es"}) == \
        ["cobot2"]
    with pytest.raises(NoProvider, match="no robot speaking 'fr' available for "
                                         "TourGuide.startTour"):
        loc.plan("TourGuide", "startTour", 1.0, {**window, "language": "fr"})
    assert loc.candidates("Speech", "say", 1.0, {"message": "", "language": "fr"}) == ["tank"]
    cobot = Locator(reg, "cobot1", COBOT, local_languages=("en",))
    assert cobot.candidates("Speech", "say", 1.0, {"message": "", "language": "es"}) == \
        ["cobot2", "tank"]


def test_no_provider_error_says_no_robot_available():
    loc = Locator(team(("cobot1", COBOT, False)), "tank", {"Speech"})
    with pytest.raises(NoProvider, match="no robot available for Escort.escort"):
        loc.plan("Escort", "escort", 1.0)
    with pytest.raises(NoProvider, match="Directory.people2office"):
        loc.plan("Directory", "people2office", 1.0)


def test_unknown_names():
    loc = Locator(registry(), "tank")
    with pytest.raises(UnknownInterface):
        loc.plan("Teleport", "beam", 0.0)
    with pytest.raises(UnknownMethod):
        loc.plan("Escort", "teleport", 0.0)


def test_expired_and_drifted_robots_are_not_candidates():
    reg = team(("cobot1", COBOT, True), ("cobot2", COBOT, True))
    fps = codec.wire_fingerprints(COBOT)
    fps["Escort.escort"] = "differs"
    reg.update(Announce("cobot3", "cobot", COBOT, True, Position(), 0, 5.0, fps), 0.0)
    reg.update(announce("cobot1", "cobot", COBOT, True, Position(), 9, 5.0), 4.0)
    loc = Locator(reg, "tank")
    assert loc.candidates("Escort", "escort", 6.0) == ["cobot1"]     # cobot2 silent, 3 drifted
    assert loc.candidates("Navigation", "goto", 4.0) == ["cobot1", "cobot2", "cobot3"]


def test_cancel_task_goes_to_the_robot_that_issued_it():
    reg = team(("cobot1", COBOT, False), ("cobot2", COBOT, True))
    loc = Locator(reg, "tank")
    task = Scheduler("cobot1").book("escort", "Office-7412", 10.0, 20.0)
    assert loc.candidates("Escort", "cancelTask", 1.0, {"taskId": task.id}) == ["cobot1"]
    with pytest.raises(UnknownTask):
        loc.plan("Escort", "cancelTask", 1.0, {"taskId": "garbage"})
    with pytest.raises(NoProvider, match="cobot9"):
        loc.plan("Escort", "cancelTask", 1.0, {"taskId": "cobot9:ab-1"})


def test_two_cobots_first_booking_to_one_next_to_the_other_then_none():
    """The issue's scenario: availability follows the robots' schedulers."""
    scheds = {r: Scheduler(r) for r in ("cobot1", "cobot2")}
    reg, seq = registry(), [0]

    def announce_all(now):
        for r, s in scheds.items():
            seq[0] += 1
            reg.update(announce(r, "cobot", COBOT, s.is_available(now), Position(),
                                seq[0], 5.0), now)

    loc = Locator(reg, "tank", {"Speech"})
    booked = []
    for now in (1.0, 2.0):
        announce_all(now)
        robot = loc.plan("Escort", "escort", now).next_candidate()
        scheds[robot].book("escort", "Office-7412", 100.0, 200.0, now=now)
        booked.append(robot)
    assert booked == ["cobot1", "cobot2"]
    announce_all(3.0)
    with pytest.raises(NoProvider, match="no robot available"):
        loc.plan("Escort", "escort", 3.0)
    scheds["cobot2"].cancel(scheds["cobot2"].tasks()[0].id)
    announce_all(4.0)
    assert loc.plan("TourGuide", "startTour", 4.0).next_candidate() == "cobot2"


def test_plan_retries_only_when_not_executed():
    plan = CallPlan("Speech.say", ["a", "b", "c"])
    assert plan.next_candidate() == "a"
    plan.mark_failed("a", executed=False)
    assert plan.next_candidate() == "b"
    plan.mark_failed("b", executed=True)
    assert plan.next_candidate() is None and plan.remaining == 0
    assert isinstance(plan.error(), Timeout)


def test_plan_exhausted_and_empty():
    plan = CallPlan("Speech.say", ["a"])
    assert plan.next_candidate() == "a"
    plan.mark_failed("a", executed=False)
    assert plan.next_candidate() is None
    assert "a" in str(plan.error())
    assert isinstance(CallPlan("Speech.say", []).error(), NoProvider)


def test_attempt_deadline_shares_the_time_left():
    plan = CallPlan("Speech.say", ["a", "b"], deadline=12.0)
    plan.next_candidate()
    assert plan.attempt_deadline(10.0) == pytest.approx(11.0)
    plan.mark_failed("a", executed=False)
    plan.next_candidate()
    assert plan.attempt_deadline(11.0) == pytest.approx(12.0)
    assert CallPlan("x", ["a"]).attempt_deadline(5.0) == float("inf")


@given(st.lists(st.booleans(), min_size=1, max_size=6))
def test_plan_never_offers_a_candidate_after_an_executed_failure(executed_flags):
    cands = [f"r{i}" for i in range(len(executed_flags))]
    plan = CallPlan("Speech.say", cands)
    offered = []
    for executed in executed_flags:
        robot = plan.next_candidate()
        if robot is None:
            break
        offered.append(robot)
        plan.mark_failed(robot, executed)
    assert plan.next_candidate() is None
    first_exec = next((i for i, e in enumerate(executed_flags) if e), None)
    expected = len(cands) if first_exec is None else first_exec + 1
    assert offered == cands[:expected]


def test_only_drifted_providers_is_a_catalogue_mismatch():
    from mrtm.core.errors import CatalogueMismatch
    reg = registry()
    fps = codec.wire_fingerprints(COBOT)
    fps["Escort.escort"] = "differs"
    reg.update(Announce("cobot3", "cobot", COBOT, True, Position(), 0, 5.0, fps), 0.0)
    with pytest.raises(CatalogueMismatch, match="cobot3"):
        Locator(reg, "tank").plan("Escort", "escort", 1.0)


def test_errors_name_the_call_the_robots_and_the_task():
    plan = CallPlan("Speech.say", ["a", "b"])
    assert str(plan.error()) == "Speech.say: no reply from none before the deadline"
    for robot in ("a", "b"):
        plan.next_candidate()
        plan.mark_failed(robot, executed=False)
    assert str(plan.error()) == "Speech.say: no reply from a, b before the deadline"
    assert str(CallPlan("Speech.say", []).error()) == "no robot available for Speech.say"
    loc = Locator(team(("cobot1", COBOT, True)), "tank")
    with pytest.raises(UnknownTask, match="^'garbage' is not a task id$"):
        loc.plan("Escort", "cancelTask", 1.0, {"taskId": "garbage"})
    with pytest.raises(NoProvider, match="^robot cobot9 holding task cobot9:ab-1 is not "
                                         "available for Escort.cancelTask$"):
        loc.plan("Escort", "cancelTask", 1.0, {"taskId": "cobot9:ab-1"})


def test_a_plan_carries_its_call_and_deadline():
    loc = Locator(team(("cobot1", COBOT, True)), "tank")
    plan = loc.plan("Speech", "say", 1.0, deadline=13.0)
    assert plan.qualname == "Speech.say" and plan.deadline == 13.0
    assert plan.next_candidate() == "cobot1" and plan.attempt_deadline(1.0) == 13.0
    plan.mark_failed("cobot1", executed=False)
    assert "Speech.say: no reply from cobot1" in str(plan.error())


def test_an_attempt_after_the_deadline_has_no_time():
    plan = CallPlan("Speech.say", ["a"], deadline=12.0)
    plan.next_candidate()
    assert plan.attempt_deadline(20.0) == 20.0


def test_local_availability_is_asked_at_the_call_time():
    asked = []
    loc = Locator(team(), "cobot1", COBOT,
                  local_available=lambda now: asked.append(now) or now < 5.0)
    assert loc.candidates("Escort", "escort", 4.0) == ["cobot1"]
    assert loc.candidates("Escort", "escort", 6.0) == []
    assert asked == [4.0, 6.0]


def test_every_robot_built_from_another_catalogue_is_named():
    reg = registry()
    fps = codec.wire_fingerprints(COBOT)
    fps["Escort.escort"] = "differs"
    for n, robot in enumerate(("cobot3", "cobot4")):
        reg.update(Announce(robot, "cobot", COBOT, True, Position(), n, 5.0, fps), 0.0)
    with pytest.raises(CatalogueMismatch, match="^no robot available for Escort.escort: "
                                                "cobot3, cobot4 built from another catalogue$"):
        Locator(reg, "tank").plan("Escort", "escort", 1.0)


def test_a_booking_made_again_after_a_robot_died_asks_the_ring_after_it_first():
    # cobot2 died (its lease ran out: gone from the registry); cobot1 has the lowest id
    reg = team(("cobot1", COBOT, True), ("cobot3", COBOT, True), ("cobot4", COBOT, True),
               ("cobot5", COBOT, False))
    loc = Locator(reg, "tank", {"Speech"})
    assert loc.candidates("TourGuide", "startTour", 1.0) == ["cobot1", "cobot3", "cobot4"]
    assert loc.candidates("TourGuide", "startTour", 1.0, after="cobot2") == \
        ["cobot3", "cobot4", "cobot1"]
    assert loc.plan("Escort", "escort", 1.0, after="cobot4").next_candidate() == "cobot1"
    # the local robot takes its place in the ring; the dead robot, back, comes last
    local = Locator(reg, "cobot4", COBOT)
    assert local.candidates("Escort", "escort", 1.0, after="cobot2") == \
        ["cobot3", "cobot4", "cobot1"]
    assert local.candidates("Escort", "escort", 1.0, after="cobot3") == \
        ["cobot4", "cobot1", "cobot3"]
