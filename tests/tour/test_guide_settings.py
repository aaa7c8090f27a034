"""A guide's settings (one validated value built from its node's parameters) and its one
distance source: the building graph its base drives, not straight lines."""
from pathlib import Path

import pytest

from mrtm.collab.matching import DEFAULT_STRATEGY
from mrtm.collab.protocol import GuideConfig
from mrtm.core.errors import ConfigError
from mrtm.kb import KnowledgeBase
from mrtm.planner import Floorplan
from mrtm.planner.selection import DETAIL_THRESHOLD
from mrtm.robot.building import Building
from mrtm.robot.distances import BuildingDistances
from mrtm.semantic.concepts import Participant
from mrtm.teambus import MemoryBus
from mrtm.wire.listeners import GuideLink
from mrtm.tour import GuideSettings, TourGuideApp

DATA = Path(__file__).with_name("two_guides.ttl")


def test_one_set_of_defaults():
    s = GuideSettings()
    assert s.strategy == DEFAULT_STRATEGY and s.detail_threshold == DETAIL_THRESHOLD
    config = s.exchange_config()
    defaults = GuideConfig()
    assert (config.strategy, config.transfer_cost, config.keep_one, config.detail_threshold,
            config.settle_in) == (defaults.strategy, defaults.transfer_cost, defaults.keep_one,
                                  defaults.detail_threshold, defaults.settle_in)
    assert GuideSettings.from_params(lambda name, default: default) == s


def test_from_params_converts_what_rosparam_gives():
    given = {"strategy": "interests", "exchange_on": "start", "mode": "give",
             "detail_threshold": 1, "transfer_cost": "2.5", "keep_one": False,
             "retention_s": 60}
    s = GuideSettings.from_params(lambda name, default: given.get(name, default))
    assert s == GuideSettings("interests", "start", "give", 1.0, 2.5, False, 60.0)
    assert s.exchange_config().transfer_cost == 2.5 and not s.exchange_config().keep_one


@pytest.mark.parametrize("name, value, message", [
    ("strategy", "nearest", "strategy: .*nearest"),
    ("exchange_on", "always", "exchange_on 'always'"),
    ("mode", "swap", "mode 'swap'"),
    ("detail_threshold", 1.5, "detail_threshold 1.5"),
    ("detail_threshold", "half", "parameter detail_threshold: a float, not 'half'"),
    ("transfer_cost", -1, "transfer_cost -1"),
    ("keep_one", "yes", "parameter keep_one: true or false, not 'yes'"),
    ("retention_s", -5, "retention_s -5"),
])
def test_a_bad_parameter_is_named(name, value, message):
    with pytest.raises(ConfigError, match=message):
        GuideSettings.from_params(lambda n, default: value if n == name else default)


# Floor 7 of two_guides.ttl with a wall: Office-7001 is the nearest office to the elevator
# as the crow flies (8.9 m) but reached only through Office-7002 (16.5 + 8.9 m).
WALLED = {"name": "walled", "places": [
    {"id": "Elevator-7", "kind": "elevator", "floor": 7, "x": 0.0, "y": 0.0},
    {"id": "Office-7001", "kind": "office", "floor": 7, "x": 8.0, "y": 4.0},
    {"id": "Office-7002", "kind": "office", "floor": 7, "x": 16.0, "y": 4.0},
    {"id": "Office-7003", "kind": "office", "floor": 7, "x": 24.0, "y": 4.0},
    {"id": "Office-7004", "kind": "office", "floor": 7, "x": 32.0, "y": 4.0}],
    "edges": [["Elevator-7", "Office-7002"], ["Office-7002", "Office-7001"],
              ["Office-7002", "Office-7003"], ["Office-7003", "Office-7004"]]}


def _guide(places):
    kb = KnowledgeBase(robot="cobot1")
    kb.load(DATA)
    link = GuideLink(MemoryBus().transport(), "cobot1")
    app = TourGuideApp("cobot1", kb, {"research"}, places, "Elevator-7",
                       drive=lambda p: True, say=lambda text, language: None,
                       ask=lambda pid, key, q: "", send=link.send, publish=link.publish,
                       floor_of=lambda p: 7)
    app.admit(Participant("anna", frozenset({"research"})))
    return app


def test_the_guide_plans_on_the_graph_its_base_drives():
    building = Building.from_dict(WALLED)
    kb = KnowledgeBase(robot="x")
    kb.load(DATA)
    straight = Floorplan(kb.locations())
    graph = BuildingDistances(building)
    assert straight.distance("Elevator-7", "Office-7001") < \
        straight.distance("Elevator-7", "Office-7002")
    assert graph.distance("Elevator-7", "Office-7001") > \
        graph.distance("Elevator-7", "Office-7002")
    topic, stops = _guide(straight).plan()
    assert topic == "research" and [s.location for s in stops] == ["Office-7001", "Office-7002"]
    topic, stops = _guide(graph).plan()
    assert topic == "research" and [s.location for s in stops] == ["Office-7002", "Office-7001"]
    # the order driven is the order planned: the base's route to the first stop is the
    # distance the planner used
    assert building.shortest_path("Elevator-7", "Office-7002").length == \
        pytest.approx(graph.distance("Elevator-7", "Office-7002"))


def test_content_at_a_place_the_building_lacks_is_refused_at_setup():
    small = dict(WALLED, places=WALLED["places"][:3],
                 edges=[["Elevator-7", "Office-7002"], ["Office-7002", "Office-7001"]])
    with pytest.raises(ConfigError, match="atrium at Office-7003"):
        _guide(BuildingDistances(Building.from_dict(small)))
