"""The building distances answer exactly what the building graph answers: from per-floor
tables on generated (tree) floors and on floors with cycles."""
from __future__ import annotations

import random

from mrtm.robot.distances import BuildingDistances
from mrtm.evaluation.generator import building_for
from mrtm.robot.building import Building, generate


def _pairs(b, n=300, seed=0):
    places = [p.id for p in b.places()]
    rng = random.Random(seed)
    return [(rng.choice(places), rng.choice(places)) for _ in range(n)]


def test_distances_equal_the_building_graph():
    b = building_for(9, 12)
    d = BuildingDistances(b)
    assert d.decomposes
    for x, y in _pairs(b):
        assert d.distance(x, y) == b.distance(x, y)          # the same float
        assert d.floor(x) == b.place(x).floor
    assert "Office-1001" in d and "nowhere" not in d


def test_floors_with_cycles_and_odd_lengths_are_exact_too():
    data = generate(3, 9)
    for f in (1, 2, 3):       # a second corridor joining the far end to the elevator area
        data["edges"].append([f"Elevator-{f}", f"Hall-{f}-5", 17.3])
        data["edges"].append([f"Office-{f}001", f"Office-{f}004", 3.7])
    b = Building.from_dict(data, "loops")
    d = BuildingDistances(b)
    assert d.decomposes and not d._table(1).tree
    for x, y in _pairs(b, 400, seed=1):
        assert d.distance(x, y) == b.distance(x, y)


def test_the_planner_helpers_agree_with_distance():
    b = building_for(3, 8)
    d = BuildingDistances(b)
    ids = [p.id for p in b.places()]
    for a in ids[::5]:
        assert d.distances(a, ids) == [d.distance(a, x) for x in ids]
    assert d.lift_distance("Elevator-2") == 0.0
    x, y = "Office-1003", "Office-3006"
    assert d.distance(x, y) == d.distance(x, "Elevator-3") + d.lift_distance(y)


def test_without_one_lift_a_floor_every_pair_is_asked():
    data = generate(2, 4)
    data["places"].append({"id": "Elevator-1b", "kind": "elevator", "floor": 1,
                           "x": 30.0, "y": 0.0})
    data["edges"].append(["Elevator-1b", "Hall-1-2"])
    b = Building.from_dict(data, "two lifts")
    d = BuildingDistances(b)
    assert not d.decomposes and d.lift_distance("Office-1001") is None
    for x, y in _pairs(b, 100):
        assert d.distance(x, y) == b.distance(x, y)
