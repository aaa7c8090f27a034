"""Quotes through the MRTM: every free guide is asked at once, the best by the caller's
rule wins, a guide that does not answer in time is passed over, never waited for."""
import threading
import time

import pytest

from mrtm.bridge.config import parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.core.errors import NoProvider
from mrtm.teambus import MemoryBus

BUS = "udpm://239.255.1.1:7000?ttl=0"
NOW = time.time()
ASK = {"startPlace": "Elevator-1", "start": NOW, "end": NOW + 3600,
       "interests": "research", "language": "en"}


def _guide(robot, coverage, wait_s, hang=None):
    def provide(m, args, deadline):
        if m.name == "quote":
            if hang is not None:
                hang.wait(10)
            return {"guide": robot, "coverage": coverage, "arrival": args["start"] + wait_s}
        return {"taskId": f"{robot}:b-1", "meetPlace": args["startPlace"]}
    return provide


@pytest.fixture
def team():
    bus, made = MemoryBus(), []

    def make(robot, provider=None, **extra):
        data = dict(robot=robot, kind="companion" if provider else "receptionist",
                    team_bus=BUS, lease_s=1.0, announce_period_s=0.2, ack_timeout_s=0.3,
                    providers={"TourGuide": {"builtin": "directory"}} if provider else {})
        data.update(extra)
        mrtm = Mrtm(parse_config(data, f"{robot}.yaml"), bus.transport(),
                    {"TourGuide": provider} if provider else {}).start()
        made.append(mrtm)
        return mrtm
    yield make
    for m in made:
        m.stop()
        m.transport.close()


def _ready(tank, *robots):
    for r in robots:
        assert tank.wait_for("TourGuide", 5, r)


def test_the_guide_with_the_most_to_tell_wins_though_another_is_nearer(team):
    tank = team("tank")
    team("cobot1", _guide("cobot1", 300, 20))
    team("cobot2", _guide("cobot2", 800, 240))
    _ready(tank, "cobot1", "cobot2")
    assert tank.call("TourGuide", "quote", ASK) == {"guide": "cobot2", "coverage": 800,
                                                    "arrival": pytest.approx(NOW + 240)}
    answers = tank.call_each("TourGuide", "quote", ASK)
    assert {r: a["coverage"] for r, a in answers.items()} == {"cobot1": 300, "cobot2": 800}


def test_the_wait_rule_takes_the_nearer(team):
    tank = team("tank", bids={"rule": "wait"})
    team("cobot1", _guide("cobot1", 300, 20))
    team("cobot2", _guide("cobot2", 800, 240))
    _ready(tank, "cobot1", "cobot2")
    assert tank.call("TourGuide", "quote", ASK)["guide"] == "cobot1"


def test_a_guide_that_never_answers_is_passed_over_by_the_deadline(team):
    hang = threading.Event()
    tank = team("tank")
    team("cobot1", _guide("cobot1", 300, 20))
    team("cobot3", _guide("cobot3", 1000, 0, hang=hang))      # would win, if it answered
    _ready(tank, "cobot1", "cobot3")
    try:
        t0 = time.monotonic()
        got = tank.call("TourGuide", "quote", ASK, deadline=tank.clock.now() + 0.8)
        took = time.monotonic() - t0
        assert got["guide"] == "cobot1"
        assert 0.75 <= took < 1.3, took          # the deadline, and not much longer
    finally:
        hang.set()


def test_an_allocated_guide_is_not_asked_and_a_bad_quote_is_dropped_and_counted(team):
    tank = team("tank")
    busy = team("cobot1", _guide("cobot1", 1000, 0))
    team("cobot2", _guide("cobot2", 400, 60))
    team("cobot4", _guide("cobot9", 1000, 0))        # speaks for another robot
    _ready(tank, "cobot1", "cobot2", "cobot4")
    busy.set_state(available=False)
    end = time.monotonic() + 5
    while any(r["robot"] == "cobot1" and r["available"] for r in tank.team()):
        assert time.monotonic() < end
        time.sleep(0.02)
    assert tank.call("TourGuide", "quote", ASK)["guide"] == "cobot2"
    assert tank.counters.snapshot()["dropped"]["bad_quote"] == 1


def test_no_quote_is_a_clear_no_provider(team):
    tank = team("tank")
    team("cobot1", _guide("cobot1", 1000, 0))
    _ready(tank, "cobot1")
    with pytest.raises(NoProvider, match="no robot speaking 'fr' available for TourGuide.quote"):
        tank.call("TourGuide", "quote", {**ASK, "language": "fr"})


def test_a_tour_naming_its_guide_goes_only_to_it(team):
    tank = team("tank")
    team("cobot1", _guide("cobot1", 300, 20))
    team("cobot2", _guide("cobot2", 800, 240))
    _ready(tank, "cobot1", "cobot2")
    window = {k: ASK[k] for k in ("startPlace", "start", "end", "language")}
    got = tank.call("TourGuide", "startTour", {**window, "guide": "cobot2"}, keep=False)
    assert got["taskId"] == "cobot2:b-1"
    with pytest.raises(NoProvider, match="cobot7 is not available for TourGuide.startTour"):
        tank.call("TourGuide", "startTour", {**window, "guide": "cobot7"})
