import itertools
import math
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from mrtm.core.errors import BadArguments, UnknownPlace
from mrtm.robot.building import (Building, Place, generate, load, office_name, parse_office)

CONFIG = Path(__file__).resolve().parents[2] / "config" / "building.yaml"


@pytest.fixture(scope="module")
def building():
    return load(CONFIG)


def test_config_has_nine_floors_with_an_elevator_each_and_the_papers_offices(building):
    assert building.floors() == list(range(1, 10))
    for f in range(1, 10):
        assert building.elevator(f) == f"Elevator-{f}"
        assert len(building.places("office", f)) >= 10
    for office in ("Office-7412", "Office-7001", "Office-3001"):
        p = building.place(office)
        assert p.kind == "office" and p.floor == parse_office(office)[0]


def test_config_matches_the_generator():
    gen = Building.from_dict(generate(), "generated")
    assert [p for p in gen.places()] == [p for p in load(CONFIG).places()]


def test_office_names():
    assert parse_office("Office-7412") == (7, 412) and office_name(7, 1) == "Office-7001"
    assert parse_office("Elevator-7") is None and parse_office("Office-0123") is None


def test_every_place_is_reachable_and_distances_are_symmetric(building):
    start = "Office-3001"
    for p in building.places():
        assert building.distance(start, p.id) == pytest.approx(building.distance(p.id, start))


def test_floor_change_goes_through_the_elevators_with_their_cost(building):
    route = building.shortest_path("Office-3001", "Office-7412")
    assert route.places[0] == "Office-3001" and route.places[-1] == "Office-7412"
    assert "Elevator-3" in route.places and "Elevator-7" in route.places
    assert building.edge("Elevator-3", "Elevator-7") == pytest.approx(10.0 + 4.0 * 4)
    assert route.length == pytest.approx(sum(route.legs))
    same_floor = building.distance("Office-7001", "Office-7412")
    assert same_floor < route.length


def test_unknown_place_is_a_bad_argument(building):
    with pytest.raises(UnknownPlace) as err:
        building.distance("Office-7412", "Office-9999")
    assert isinstance(err.value, BadArguments) and "Office-9999" in str(err.value)


def test_bad_descriptions_name_the_problem(tmp_path):
    with pytest.raises(ValueError, match="unknown place 'Nowhere'"):
        Building.from_dict({"places": [{"id": "A", "floor": 1, "x": 0, "y": 0}],
                            "edges": [["A", "Nowhere"]]}, "test.yaml")
    bad = tmp_path / "b.yaml"
    bad.write_text("places:\n  - {id: A, floor: 1}\n")
    with pytest.raises(ValueError, match="b.yaml"):
        Building.from_yaml(bad)
    with pytest.raises(ValueError, match="twice"):
        Building([Place("A", "office", 1, 0, 0)] * 2, [])


def test_unreachable_goal():
    b = Building([Place("A", "office", 1, 0, 0), Place("B", "office", 1, 1, 0)], [])
    with pytest.raises(UnknownPlace, match="cannot be reached"):
        b.shortest_path("A", "B")
    assert b.distance("A", "A") == 0.0


def brute_force(building, a, b):
    """Shortest simple path by trying every ordering of intermediate nodes."""
    nodes = [p.id for p in building.places() if p.id not in (a, b)]
    best = math.inf if a != b else 0.0
    for k in range(len(nodes) + 1):
        for mid in itertools.permutations(nodes, k):
            path = (a, *mid, b)
            try:
                cost = sum(building.edge(u, v) for u, v in zip(path, path[1:]))
            except KeyError:
                continue
            best = min(best, cost)
    return best


@st.composite
def small_graphs(draw):
    n = draw(st.integers(2, 6))
    places = [Place(f"P{i}", "office", 1, float(i), 0.0) for i in range(n)]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs)))
    edges = [(f"P{i}", f"P{j}", draw(st.floats(0.0, 50.0, allow_nan=False)))
             for i, j in chosen]
    return Building(places, edges)


@settings(max_examples=150, deadline=None)
@given(small_graphs(), st.data())
def test_dijkstra_matches_brute_force(building, data):
    ids = [p.id for p in building.places()]
    a, b = data.draw(st.sampled_from(ids)), data.draw(st.sampled_from(ids))
    expected = brute_force(building, a, b)
    if expected == math.inf:
        with pytest.raises(UnknownPlace):
            building.shortest_path(a, b)
    else:
        route = building.shortest_path(a, b)
        assert route.length == pytest.approx(expected)
        assert all(building.edge(u, v) == c for (u, v), c in
                   zip(zip(route.places, route.places[1:]), route.legs))
