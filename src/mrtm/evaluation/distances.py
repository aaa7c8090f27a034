"""Distances over the building graph, fast enough for the planner's many queries.

``Building.distance`` runs Dijkstra on every call (about 0.15 ms on the generated
building); the planner asks thousands of distances per plan. :class:`BuildingDistances`
keeps the building's own answers in a table. When every edge between two floors joins
elevator areas and each floor has one elevator area (true of
``mrtm.robot.building.generate``), every path between floors passes through the two
floors' elevator areas, so d(a, b) = d(a, E_a) + d(E_a, E_b) + d(E_b, b) exactly and only
same-floor distances are asked of the building. Otherwise every pair is asked.
"""
from __future__ import annotations

import logging

from mrtm.robot.building import Building

log = logging.getLogger(__name__)

__all__ = ["BuildingDistances"]


class BuildingDistances:
    """The planner's ``Distances`` over a :class:`Building`, cached (see module doc)."""

    def __init__(self, building: Building):
        self.building = building
        self._floor = {p.id: p.floor for p in building.places()}
        self._cache: dict[tuple[str, str], float] = {}
        lifts: dict[int, list[str]] = {}
        for p in building.places("elevator"):
            lifts.setdefault(p.floor, []).append(p.id)
        self._lift = {f: ids[0] for f, ids in lifts.items() if len(ids) == 1}
        self.decomposes = (set(self._lift) == set(building.floors()) and all(
            self._floor[a] == self._floor[b] or (a in self._lift.values()
                                                 and b in self._lift.values())
            for a in self._floor for b in building.neighbours(a)))
        log.debug("distances of %s: decomposed by elevator areas: %s",
                  building.name, self.decomposes)

    def __contains__(self, place: object) -> bool:
        return place in self._floor

    def floor(self, place: str) -> int:
        """The floor of a place."""
        return self._floor[place]

    def _graph(self, a: str, b: str) -> float:
        key = (a, b) if a <= b else (b, a)
        d = self._cache.get(key)
        if d is None:
            d = self._cache[key] = self.building.distance(*key)
        return d

    def distance(self, a: str, b: str) -> float:
        """Shortest-path cost from a to b in metres-equivalent (the building's own)."""
        if a == b:
            return 0.0
        fa, fb = self._floor[a], self._floor[b]
        if fa == fb or not self.decomposes:
            return self._graph(a, b)
        ea, eb = self._lift[fa], self._lift[fb]
        return self._graph(a, ea) + self._graph(ea, eb) + self._graph(eb, b)
