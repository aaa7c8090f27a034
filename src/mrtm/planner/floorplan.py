"""Distances between locations of the building, on one floor and across floors.

On one floor the distance is the Euclidean distance of (x, y), exactly as
``docs/scenario.md`` fixes it. Across floors a robot rides an elevator: the
distance is the walk from the start to the nearest elevator area on its floor, plus
``floor_cost`` per floor travelled, plus the walk from the nearest elevator area on the
target floor to the target. When either floor has no elevator area (a Location of kind
``elevator``), the distance falls back to the (x, y) distance plus the per-floor cost.
"""
from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from types import MappingProxyType
from typing import Protocol, Union, runtime_checkable

from mrtm.semantic.concepts import Location
from mrtm.planner.errors import PlannerError

log = logging.getLogger(__name__)

FLOOR_COST = 10.0
"""Default cost of riding the elevator one floor, in the unit of x and y (metres)."""

ELEVATOR = "elevator"


@runtime_checkable
class Distances(Protocol):
    """What the planner needs of a building: which places exist, and how far apart.

    A Distances may also offer, for faster plans (``mrtm.planner.delivery``):
    ``floor(place)``; ``lift_distance(place)``, the term added last in every distance to
    that place from another floor (the rest depends only on the start and the floor, and
    is at least the start's own ``lift_distance``), or None; and ``distances(a, places)``,
    the list of ``distance(a, b)`` for those places.
    """

    def __contains__(self, place: object) -> bool: ...

    def distance(self, a: str, b: str) -> float: ...


class Floorplan:
    """Locations by id with the distance between any two of them."""

    def __init__(self, locations: Mapping[str, Location] | list[Location] | tuple,
                 floor_cost: float = FLOOR_COST):
        if isinstance(locations, Mapping):
            table = dict(locations)
        else:
            table = {loc.id: loc for loc in locations}
        if floor_cost < 0:
            raise PlannerError(f"floor_cost must not be negative, got {floor_cost!r}")
        self._table = table
        self.locations: Mapping[str, Location] = MappingProxyType(table)
        self.floor_cost = float(floor_cost)
        elevators: dict[int, list[Location]] = {}
        for loc in table.values():
            if loc.kind == ELEVATOR:
                elevators.setdefault(loc.floor, []).append(loc)
        self._elevators = elevators

    def __contains__(self, location_id: object) -> bool:
        return location_id in self.locations

    def get(self, location_id: str) -> Location:
        """The location with this id; PlannerError when the plan does not hold it."""
        try:
            return self.locations[location_id]
        except KeyError:
            raise PlannerError(f"unknown location {location_id!r}") from None

    def _to_elevator(self, loc: Location) -> float | None:
        lifts = self._elevators.get(loc.floor)
        if not lifts:
            return None
        return min(loc.distance(lift) for lift in lifts)

    def floor(self, location_id: str) -> int:
        """The floor of a location."""
        return self.get(location_id).floor

    def lift_distance(self, location_id: str) -> float | None:
        """The walk between a location and the nearest elevator area of its floor (None
        when the floor has none): the last term of a distance from another floor."""
        return self._to_elevator(self.get(location_id))

    def distances(self, a: str, places) -> list[float]:
        """``[distance(a, b) for b in places]``, faster."""
        src, floor = self.get(a), self.get(a).floor
        here, table = src.distance, self._table
        try:
            return [here(dst) if dst.floor == floor else self.distance(src, dst)
                    for dst in map(table.__getitem__, places)]
        except KeyError as exc:
            raise PlannerError(f"unknown location {exc.args[0]!r}") from None

    def distance(self, a: str | Location, b: str | Location) -> float:
        """Distance from a to b (ids or Location objects), see the module docstring."""
        src = a if isinstance(a, Location) else self.get(a)
        dst = b if isinstance(b, Location) else self.get(b)
        if src.floor == dst.floor:
            return src.distance(dst)
        ride = self.floor_cost * abs(src.floor - dst.floor)
        out, into = self._to_elevator(src), self._to_elevator(dst)
        if out is None or into is None:
            return src.distance(dst) + ride
        return out + ride + into


Places = Union[Distances, Mapping[str, Location], Iterable[Location]]
"""A Floorplan or any other Distances (e.g. a building graph), or Location objects."""


def as_floorplan(locations: Places, floor_cost: float = FLOOR_COST) -> Distances:
    """Distances as they are, or a Floorplan built from Location objects (a mapping too)."""
    if isinstance(locations, Mapping) or not isinstance(locations, Distances):
        return Floorplan(locations if isinstance(locations, Mapping) else list(locations),
                         floor_cost)
    return locations


def require(plan: Distances, place: str | None) -> str:
    """The place id, when the plan holds it; PlannerError naming it otherwise."""
    if place is None or place not in plan:
        raise PlannerError(f"unknown location {place!r}")
    return place
