"""The cached building distances answer exactly what the building graph answers."""
from __future__ import annotations

import random

import pytest

from mrtm.evaluation.distances import BuildingDistances
from mrtm.evaluation.generator import building_for


def test_distances_equal_the_building_graph():
    b = building_for(9, 12)
    d = BuildingDistances(b)
    assert d.decomposes
    places = [p.id for p in b.places()]
    rng = random.Random(0)
    for _ in range(200):
        x, y = rng.choice(places), rng.choice(places)
        assert d.distance(x, y) == pytest.approx(b.distance(x, y))
        assert d.floor(x) == b.place(x).floor
    assert "Office-1001" in d and "nowhere" not in d
