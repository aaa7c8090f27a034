"""Content delivery within the selected topic, and the overlap rule (paper §5.4).

A visit plan is an ordered tuple of :class:`Stop`. At every stop the robot tells the
introductions left there, and the details too when the participants interested in the
topic who have not heard all of that stop's details are at least ``detail_threshold`` of
the group. A stop with nothing to tell is left out. When another guide covers the same
topic, the plan starts at the stop farthest from those guides (the largest distance to
the nearest of them); otherwise at the stop nearest the robot. It then always goes to
the nearest stop not yet visited. Ties go to the location id that sorts first.
"""
from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from mrtm.semantic.concepts import DETAILS, INTRODUCTION, Content, Participant, Robot
from mrtm.planner.errors import PlannerError
from mrtm.planner.floorplan import (FLOOR_COST, Distances, Floorplan, Places, as_floorplan,
                                    require)
from mrtm.planner.selection import (DETAIL_THRESHOLD, Coverage, exact_share,
                                    remaining_content)

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Stop:
    """One location of a visit plan and the content ids told there, introductions first."""
    location: str
    contents: tuple[str, ...]
    with_details: bool = False


def _stops(topic: str, group: list[Participant], contents: Iterable[Content],
           detail_threshold: float) -> dict[str, Stop]:
    share = exact_share(detail_threshold)
    interested = [p for p in group if topic in p.interests]
    at: dict[str, list[Content]] = {}
    for item in remaining_content(topic, interested, contents):
        at.setdefault(item.location, []).append(item)
    stops = {}
    for where, items in at.items():
        intros = sorted(c.id for c in items if c.level == INTRODUCTION)
        details = sorted(c.id for c in items if c.level == DETAILS)
        keen = sum(1 for p in interested if any(d not in p.knowledge for d in details))
        told_details = bool(details) and keen >= share * len(group)
        told = tuple(intros + (details if told_details else []))
        if told:
            stops[where] = Stop(where, told, told_details)
    return stops


def told_items(topic: str, participants: Iterable[Participant], contents: Iterable[Content],
               detail_threshold: float = DETAIL_THRESHOLD) -> frozenset[str]:
    """Ids of the items of ``topic`` that a plan for this group would tell (every stop)."""
    stops = _stops(topic, list(participants), contents, detail_threshold)
    return frozenset(cid for stop in stops.values() for cid in stop.contents)


def plan_delivery(robot: Robot, topic: str, participants: Iterable[Participant],
                  contents: Iterable[Content],
                  locations: Places,
                  others: Iterable[Coverage] = (), *,
                  detail_threshold: float = DETAIL_THRESHOLD,
                  floor_cost: float = FLOOR_COST) -> tuple[Stop, ...]:
    """The ordered visit plan of ``topic`` for the robot's group (see the module doc)."""
    plan = as_floorplan(locations, floor_cost)
    if robot.location is None:
        raise PlannerError(f"robot {robot.id!r} has no location")
    here = require(plan, robot.location)
    stops = _stops(topic, list(participants), contents, detail_threshold)
    for where in stops:
        require(plan, where)
    guides = [o.location for o in others
              if o.topic == topic and o.robot != robot.id and o.location in plan]
    todo = set(stops)
    order: list[str] = []
    if todo and guides:
        first = min(todo, key=lambda s: (-min(plan.distance(g, s) for g in guides),
                                         plan.distance(here, s), s))
        log.debug("topic %s shared with other guides: start at %s", topic, first)
        order.append(first)
        todo.discard(first)
        here = first
    order += _nearest_next(plan, here, todo)
    return tuple(stops[s] for s in order)


def _distances(plan: Distances, a: str, places: list[str]) -> list[float]:
    fast = getattr(plan, "distances", None)
    return fast(a, places) if fast is not None else [plan.distance(a, b) for b in places]


def _nearest(plan: Distances, here: str, places) -> tuple[float, str]:
    """(distance, place) of the place nearest ``here``, ties to the smaller id."""
    places = list(places)
    near = _distances(plan, here, places)
    low = min(near)
    if near.count(low) == 1:
        return low, places[near.index(low)]
    return low, min(s for s, x in zip(places, near) if x == low)


def _nearest_next(plan: Distances, here: str, todo: set[str]) -> list[str]:
    """From ``here``, always the nearest place of ``todo`` not yet visited (ties: id).

    When the plan offers ``floor`` and ``lift_distance`` (see ``Distances``), only the
    places of the current floor are compared one by one; of another floor only the few
    nearest its elevator area can be nearest, and none when a place of this floor is
    nearer than this floor's elevator area. Same order as comparing every place."""
    floor_of = getattr(plan, "floor", None)
    lift_of = getattr(plan, "lift_distance", None)
    lifts = {} if floor_of is None or lift_of is None else \
        {s: lift_of(s) for s in todo | {here}}
    if not todo or floor_of is None or lift_of is None or None in lifts.values():
        order = []
        while todo:
            here = _nearest(plan, here, todo)[1]
            order.append(here)
            todo.discard(here)
        return order
    left: dict[int, set[str]] = {}
    for s in todo:
        left.setdefault(floor_of(s), set()).add(s)
    queues = {f: sorted((lifts[s], s) for s in places) for f, places in left.items()}
    heads = dict.fromkeys(queues, 0)
    order = []
    while len(order) < len(todo):
        mine = left.get(floor_of(here))
        best = _nearest(plan, here, mine) if mine else None
        if best is None or best[0] >= lifts[here]:
            for f, queue in queues.items():
                if f == floor_of(here) or not left[f]:
                    continue
                i = heads[f]
                while queue[i][1] not in left[f]:
                    i += 1
                heads[f] = i
                # d = (what depends on here and f) + lift_distance: the nearest to the
                # lift are the candidates (all those a rounding apart, for the id tie)
                limit = queue[i][0] + 1e-9 * (1.0 + abs(plan.distance(here, queue[i][1])))
                near = []
                while i < len(queue) and queue[i][0] <= limit:
                    if queue[i][1] in left[f]:
                        near.append(queue[i][1])
                    i += 1
                cand = _nearest(plan, here, near)
                best = cand if best is None or cand < best else best
        here = best[1]
        left[floor_of(here)].discard(here)
        order.append(here)
    return order


def overlaps(a: str | None, b: str | None, locations: Places, radius: float = 0.0) -> bool:
    """True when two next points are the same place, or within ``radius`` of each other.

    With a Floorplan, points on different floors never overlap.
    """
    if a is None or b is None:
        return False
    if a == b:
        return True
    plan = as_floorplan(locations)
    if radius <= 0 or a not in plan or b not in plan:
        return False
    if isinstance(plan, Floorplan) and plan.get(a).floor != plan.get(b).floor:
        return False
    return plan.distance(a, b) <= radius


def replan_next(robot_id: str, current: str, route: Sequence[str],
                announced: Mapping[str, str | None],
                locations: Places, *,
                radius: float = 0.0, floor_cost: float = FLOOR_COST) -> str | None:
    """The robot's next point under the overlap rule.

    ``route`` is the robot's remaining plan, ``route[0]`` its announced next point;
    ``announced`` maps other robots to their announced next points. When ``route[0]``
    overlaps the point of a robot with a lower id (string order), this robot re-plans:
    the nearest point of ``route`` from ``current`` that overlaps no lower id's point,
    preferring points that overlap nobody. Otherwise ``route[0]`` is kept. None when the
    route is empty or every point of it overlaps (wait and ask again).
    """
    if not route:
        return None
    plan = as_floorplan(locations, floor_cost)
    lower = [p for r, p in announced.items() if r < robot_id and p is not None]
    higher = [p for r, p in announced.items() if r > robot_id and p is not None]
    if not any(overlaps(route[0], p, plan, radius) for p in lower):
        return route[0]
    free = [s for s in dict.fromkeys(route)
            if not any(overlaps(s, p, plan, radius) for p in lower)]
    if not free:
        log.info("robot %s: every remaining point overlaps a lower id, waiting", robot_id)
        return None
    start = require(plan, current)
    best = min(free, key=lambda s: (any(overlaps(s, p, plan, radius) for p in higher),
                                    plan.distance(start, s), s))
    log.info("robot %s: %s overlaps a lower id, next point now %s", robot_id, route[0], best)
    return best
