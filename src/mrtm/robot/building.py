"""The building graph: floors 1..9 of offices, corridors and an elevator area per floor.

Offices are named ``Office-<floor><room>``: ``Office-7412`` is room 412 on floor 7. The
elevator area of floor 7 is ``Elevator-7``. Positions are x, y in metres on the floor plan.
Edges carry lengths in metres; an elevator ride between floors F and G costs
``wait_m + per_floor_m * |F - G|`` *metres-equivalent* (what walking that far would take),
so every cost divided by a speed is a travel time. Shortest paths by Dijkstra.

In ROS's ``map`` frame (tf, goals, markers) every floor lies flat at its own height:
``z = (floor - 1) * floor_height_m`` (4 m unless the YAML says otherwise), so one frame holds
all the storeys and a pose's z names its floor.

YAML (``config/building.yaml``)::

    name: ...
    floor_height_m: 4.0               # optional: z of floor F is (F - 1) * this, in map
    elevator: {wait_m: 10.0, per_floor_m: 4.0}
    places:
      - {id: Elevator-7, kind: elevator, floor: 7, x: 0.0, y: 0.0}
    edges:
      - [Elevator-7, Hall-7-1]        # length: straight-line distance
      - [Hall-7-1, Office-7001, 4.0]  # or given
"""
from __future__ import annotations

import heapq
import math
import re
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Iterable, Mapping

import yaml

from ..core.errors import ConfigError, UnknownPlace

__all__ = ["START_PLACE", "Place", "Route", "Building", "generate", "office_name", "parse_office",
           "elevator_name", "load", "FLOOR_HEIGHT_M"]

#: Default height between two floors in the map frame, metres.
FLOOR_HEIGHT_M = 4.0
#: Where a robot stands, and a tour starts, when nothing says otherwise: floor 1's lift.
START_PLACE = "Elevator-1"

_OFFICE = re.compile(r"^Office-([1-9])(\d{3})$")


def office_name(floor: int, room: int) -> str:
    """``office_name(7, 412)`` -> ``'Office-7412'``."""
    return f"Office-{floor}{room:03d}"


def parse_office(name: str) -> tuple[int, int] | None:
    """``'Office-7412'`` -> ``(7, 412)``; None for anything else."""
    m = _OFFICE.match(name)
    return (int(m.group(1)), int(m.group(2))) if m else None


def elevator_name(floor: int) -> str:
    return f"Elevator-{floor}"


@dataclass(frozen=True)
class Place:
    """A node of the graph."""
    id: str
    kind: str       # office | elevator | corridor
    floor: int
    x: float
    y: float


@dataclass(frozen=True)
class Route:
    """A shortest path: the places from start to goal, and the cost of each leg."""
    places: tuple[str, ...]
    legs: tuple[float, ...]

    @property
    def length(self) -> float:
        return sum(self.legs)


class Building:
    """An undirected weighted graph of places."""

    def __init__(self, places: Iterable[Place], edges: Iterable[tuple[str, str, float]],
                 name: str = "building", floor_height_m: float = FLOOR_HEIGHT_M):
        if not floor_height_m > 0:
            raise ConfigError(f"floor_height_m must be positive, not {floor_height_m}")
        self.name = name
        self.floor_height_m = float(floor_height_m)
        self._places: dict[str, Place] = {}
        for p in places:
            if p.id in self._places:
                raise ConfigError(f"place {p.id!r} defined twice")
            self._places[p.id] = p
        self._adj: dict[str, dict[str, float]] = {p: {} for p in self._places}
        for a, b, length in edges:
            for end in (a, b):
                if end not in self._places:
                    raise ConfigError(f"edge {a} - {b}: unknown place {end!r}")
            if length < 0 or math.isnan(length):
                raise ConfigError(f"edge {a} - {b}: bad length {length}")
            if a == b:
                continue
            best = min(length, self._adj[a].get(b, math.inf))
            self._adj[a][b] = self._adj[b][a] = best

    # -- loading ------------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping, source: str = "building") -> "Building":
        """Build from the YAML structure; ValueError names ``source`` and the entry."""
        try:
            places = [Place(str(p["id"]), str(p.get("kind", "office")), int(p["floor"]),
                            float(p["x"]), float(p["y"])) for p in data["places"]]
            by_id = {p.id: p for p in places}
            edges = []
            for e in data.get("edges", []):
                a, b = str(e[0]), str(e[1])
                if len(e) > 2:
                    length = float(e[2])
                elif a in by_id and b in by_id:
                    length = math.hypot(by_id[a].x - by_id[b].x, by_id[a].y - by_id[b].y)
                else:
                    length = 0.0    # the constructor names the unknown place
                edges.append((a, b, length))
            lift = data.get("elevator") or {}
            wait, per = float(lift.get("wait_m", 10.0)), float(lift.get("per_floor_m", 4.0))
            lifts = sorted((p for p in places if p.kind == "elevator"), key=lambda p: p.floor)
            for i, a in enumerate(lifts):
                for b in lifts[i + 1:]:
                    if a.floor != b.floor:
                        edges.append((a.id, b.id, wait + per * abs(a.floor - b.floor)))
            return cls(places, edges, str(data.get("name", "building")),
                       float(data.get("floor_height_m", FLOOR_HEIGHT_M)))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise ConfigError(f"{source}: bad building description: {exc}") from exc

    @classmethod
    def from_yaml(cls, path: str | FilePath) -> "Building":
        with open(path, encoding="utf-8") as fh:
            return cls.from_dict(yaml.safe_load(fh), str(path))

    # -- queries ------------------------------------------------------------------
    def __contains__(self, place: str) -> bool:
        return place in self._places

    def place(self, place: str) -> Place:
        try:
            return self._places[place]
        except KeyError:
            raise UnknownPlace(f"no place {place!r} in {self.name}") from None

    def places(self, kind: str | None = None, floor: int | None = None) -> list[Place]:
        return sorted((p for p in self._places.values()
                       if (kind is None or p.kind == kind)
                       and (floor is None or p.floor == floor)), key=lambda p: p.id)

    def floors(self) -> list[int]:
        return sorted({p.floor for p in self._places.values()})

    def neighbours(self, place: str) -> dict[str, float]:
        self.place(place)
        return dict(self._adj[place])

    def edge(self, a: str, b: str) -> float:
        """Cost of the direct edge a - b; UnknownPlace or KeyError when there is none."""
        self.place(a)
        return self._adj[a][b]

    def elevator(self, floor: int) -> str:
        """The elevator area of a floor."""
        lifts = [p.id for p in self.places("elevator", floor)]
        if not lifts:
            raise UnknownPlace(f"no elevator area on floor {floor} of {self.name}")
        return lifts[0]

    def shortest_path(self, start: str, goal: str) -> Route:
        """Dijkstra; ties broken by place id so the route is deterministic."""
        self.place(start)
        self.place(goal)
        dist = {start: 0.0}
        prev: dict[str, str] = {}
        heap = [(0.0, start)]
        done: set[str] = set()
        while heap:
            d, node = heapq.heappop(heap)
            if node in done:
                continue
            if node == goal:
                break
            done.add(node)
            for nxt, cost in sorted(self._adj[node].items()):
                nd = d + cost
                if nd < dist.get(nxt, math.inf):
                    dist[nxt] = nd
                    prev[nxt] = node
                    heapq.heappush(heap, (nd, nxt))
        if goal not in dist:
            raise UnknownPlace(f"{goal} cannot be reached from {start} in {self.name}")
        path = [goal]
        while path[-1] != start:
            path.append(prev[path[-1]])
        path.reverse()
        legs = tuple(self._adj[a][b] for a, b in zip(path, path[1:]))
        return Route(tuple(path), legs)

    def distance(self, a: str, b: str) -> float:
        """Cost of the shortest path from a to b (metres-equivalent)."""
        return self.shortest_path(a, b).length

    # -- the map frame ------------------------------------------------------------
    def z_of(self, floor: float) -> float:
        """Height of ``floor`` (fractional between two floors) in the map frame."""
        return (floor - 1) * self.floor_height_m

    def floor_at(self, z: float) -> int:
        """The floor whose height is nearest ``z``."""
        return int(round(z / self.floor_height_m)) + 1

    def xyz(self, place: str) -> tuple[float, float, float]:
        """Where ``place`` is in the map frame."""
        p = self.place(place)
        return p.x, p.y, self.z_of(p.floor)

    def nearest(self, x: float, y: float, z: float) -> Place:
        """The place nearest (x, y) on the floor of height ``z``."""
        floor = self.floor_at(z)
        on_floor = self.places(floor=floor)
        if not on_floor:
            raise UnknownPlace(f"z = {z:g} m is floor {floor}, which {self.name} does not have")
        return min(on_floor, key=lambda p: (math.hypot(p.x - x, p.y - y), p.id))

    def place_at(self, x: float, y: float, z: float, tolerance_m: float = 0.5) -> Place:
        """The place at (x, y, z) of the map frame; UnknownPlace when none is within
        ``tolerance_m`` (a navigation goal must name a place of the graph)."""
        p = self.nearest(x, y, z)
        if math.hypot(p.x - x, p.y - y) > tolerance_m or \
                abs(self.z_of(p.floor) - z) > tolerance_m:
            raise UnknownPlace(f"no place of {self.name} at ({x:g}, {y:g}, {z:g}) in the map "
                               f"frame (nearest: {p.id} at {self.xyz(p.id)})")
        return p


def generate(floors: int = 9, offices_per_floor: int = 10,
             extra: Iterable[str] = ("Office-7412",), hall_m: float = 8.0,
             door_m: float = 4.0) -> dict:
    """The YAML structure of a regular building: on each floor an elevator area at the
    origin, a corridor of halls every ``hall_m`` metres along x, offices ``F001``... on
    alternate sides of it ``door_m`` away, and the ``extra`` offices at the corridor's end."""
    places, edges = [], []
    halls = max(1, math.ceil(offices_per_floor / 2))
    extras: dict[int, list[str]] = {}
    for name in extra:
        parsed = parse_office(name)
        if parsed is None:
            raise ValueError(f"not an office name: {name!r}")
        extras.setdefault(parsed[0], []).append(name)
    for f in range(1, floors + 1):
        lift = elevator_name(f)
        places.append({"id": lift, "kind": "elevator", "floor": f, "x": 0.0, "y": 0.0})
        prev = lift
        for k in range(1, halls + 1):
            hall = f"Hall-{f}-{k}"
            places.append({"id": hall, "kind": "corridor", "floor": f,
                           "x": k * hall_m, "y": 0.0})
            edges.append([prev, hall])
            prev = hall
        for r in range(1, offices_per_floor + 1):
            k = (r + 1) // 2
            side = door_m if r % 2 else -door_m
            office = office_name(f, r)
            places.append({"id": office, "kind": "office", "floor": f,
                           "x": k * hall_m, "y": side})
            edges.append([f"Hall-{f}-{k}", office])
        for i, office in enumerate(sorted(set(extras.get(f, ())))):
            if any(p["id"] == office for p in places):
                continue
            places.append({"id": office, "kind": "office", "floor": f,
                           "x": halls * hall_m + door_m, "y": door_m * (i - 0.5)})
            edges.append([prev, office])
    return {"name": f"{floors}-storey building", "elevator": {"wait_m": 10.0, "per_floor_m": 4.0},
            "places": places, "edges": edges}


def load(path: str | FilePath | None = None) -> Building:
    """The building of ``path``, or a generated nine-storey one."""
    if path is None:
        return Building.from_dict(generate(), "generated")
    return Building.from_yaml(path)
