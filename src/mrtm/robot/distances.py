"""Distances over the building graph, fast enough for the planner's many queries: the one
distance source of the deployed guides' plans, their base's driving and the evaluation.

``Building.distance`` runs Dijkstra on every call (about 0.15 ms on the generated
building); the planner asks thousands of distances per plan. When every edge between two
floors joins elevator areas and each floor has one elevator area (true of
``mrtm.robot.building.generate``), every path between floors passes through the two
floors' elevator areas, so d(a, b) = d(a, E_a) + d(E_a, E_b) + d(E_b, b) exactly, and a
shortest path between two places of one floor never leaves it. :class:`BuildingDistances`
then keeps, per floor, a table of the distances between its places, filled a source at a
time on the floor's own graph (one walk of the floor when it is a tree, as generated
floors are; Dijkstra otherwise), each value the one Dijkstra from the smaller id gives;
the nine lift-to-lift rides are asked of the building. Otherwise every pair is asked of
the building, once.
"""
from __future__ import annotations

import heapq
import logging
import math
from array import array

from mrtm.robot.building import Building

log = logging.getLogger(__name__)

__all__ = ["BuildingDistances"]


class _Floor:
    """The places of one floor, their graph, and rows of distances from each (lazily)."""

    def __init__(self, building: Building, floor: int):
        self.ids = [p.id for p in building.places(floor=floor)]
        self.index = {pid: i for i, pid in enumerate(self.ids)}
        self.adj = [sorted((self.index[m], c) for m, c in building.neighbours(pid).items()
                           if m in self.index) for pid in self.ids]
        edges = sum(len(a) for a in self.adj) // 2
        self.tree = edges == len(self.ids) - 1
        self.rows: list[array | None] = [None] * len(self.ids)

    def row(self, i: int) -> array:
        row = self.rows[i]
        if row is None:
            row = self.rows[i] = self._walk(i) if self.tree else self._dijkstra(i)
        return row

    def _walk(self, start: int) -> array:
        dist = array("d", [math.inf]) * len(self.ids)
        dist[start] = 0.0
        stack = [start]
        while stack:
            node = stack.pop()
            d = dist[node]
            for nxt, cost in self.adj[node]:
                if dist[nxt] == math.inf:
                    dist[nxt] = d + cost
                    stack.append(nxt)
        return dist

    def _dijkstra(self, start: int) -> array:
        # as Building.shortest_path: (distance, id) order, neighbours by id, strict <
        dist = array("d", [math.inf]) * len(self.ids)
        dist[start] = 0.0
        heap = [(0.0, self.ids[start], start)]
        done = set()
        while heap:
            d, _, node = heapq.heappop(heap)
            if node in done:
                continue
            done.add(node)
            for nxt, cost in sorted(self.adj[node], key=lambda e: self.ids[e[0]]):
                nd = d + cost
                if nd < dist[nxt]:
                    dist[nxt] = nd
                    heapq.heappush(heap, (nd, self.ids[nxt], nxt))
        return dist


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
        self._floors: dict[int, _Floor] = {}
        log.debug("distances of %s: decomposed by elevator areas: %s",
                  building.name, self.decomposes)

    def __contains__(self, place: object) -> bool:
        return place in self._floor

    def floor(self, place: str) -> int:
        """The floor of a place."""
        return self._floor[place]

    def _table(self, floor: int) -> _Floor:
        table = self._floors.get(floor)
        if table is None:
            table = self._floors[floor] = _Floor(self.building, floor)
        return table

    def _graph(self, a: str, b: str) -> float:
        key = (a, b) if a <= b else (b, a)
        if self.decomposes and self._floor[a] == self._floor[b]:
            table = self._table(self._floor[a])
            return table.row(table.index[key[0]])[table.index[key[1]]]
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

    def lift_distance(self, place: str) -> float | None:
        """d(lift of the place's floor, place), the last term of every distance to it from
        another floor; None when the building does not decompose by lifts."""
        if not self.decomposes:
            return None
        return self._graph(self._lift[self._floor[place]], place)

    def distances(self, a: str, places) -> list[float]:
        """``[distance(a, b) for b in places]``, faster for places of a's floor."""
        fa = self._floor[a]
        if not self.decomposes:
            return [self.distance(a, b) for b in places]
        table = self._table(fa)
        ia, index, floor_of, row = table.index[a], table.index, self._floor, table.row
        mine = row(ia)
        return [self.distance(a, b) if floor_of[b] != fa else
                0.0 if b == a else mine[index[b]] if a < b else row(index[b])[ia]
                for b in places]
