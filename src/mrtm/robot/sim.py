"""A simulated robot base: the stand-in for a CoBot's motors and LIDAR.

The robot follows the building's shortest path at ``speed_mps`` in the injected clock's
time (a ``ScaledClock`` runs faster than real time, a ``ManualClock`` only when a test moves
it), so a trip of cost *d* takes *d / speed* simulated seconds. Motion is computed from the
start time, not stepped: ``pose()`` is exact at any instant. ``stop()`` freezes the robot
where it is, possibly between two places; the next trip starts from there.
"""
from __future__ import annotations

import logging
import math
import threading
from dataclasses import dataclass

from ..core.clock import Clock
from .building import Building

__all__ = ["Pose", "SimRobot"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Pose:
    """Where the robot is: its nearest place, that place's floor, x, y, whether it moves,
    and its height in the map frame (between two floors' in an elevator)."""
    place: str
    floor: int
    x: float
    y: float
    moving: bool
    stamp: float
    z: float = 0.0


@dataclass(frozen=True)
class _Leg:
    # Along edge a-b, starting at ``d0`` metres from a, moving ``sign`` (+1 toward b).
    a: str
    b: str
    d0: float
    sign: int
    cost: float


class _Motion:
    def __init__(self, goal: str, legs: list[_Leg], start: float, speed: float):
        self.goal = goal
        self.legs = legs
        self.start = start
        self.speed = speed
        self.length = sum(leg.cost for leg in legs)
        self.arrival = start + self.length / speed
        self.stopped = threading.Event()

    def state(self, now: float) -> tuple[str, str, float]:
        """(a, b, metres from a) at ``now``."""
        s = min(self.length, max(0.0, (now - self.start) * self.speed))
        for leg in self.legs:
            if s <= leg.cost:
                return leg.a, leg.b, leg.d0 + leg.sign * s
            s -= leg.cost
        return self.goal, self.goal, 0.0


class SimRobot:
    """A robot base in ``building`` starting at ``place``. Thread-safe."""

    def __init__(self, building: Building, clock: Clock, place: str, speed_mps: float = 1.0):
        if speed_mps <= 0:
            raise ValueError(f"speed must be positive, not {speed_mps}")
        building.place(place)
        self.building = building
        self.clock = clock
        self.speed = float(speed_mps)
        self._at = (place, place, 0.0)        # edge a-b, metres from a
        self._motion: _Motion | None = None
        self._lock = threading.Lock()

    # -- state -----------------------------------------------------------------------
    def _settle(self, now: float) -> tuple[str, str, float]:
        m = self._motion
        if m is not None:
            self._at = m.state(now)
            if now >= m.arrival:
                self._motion = None
        return self._at

    def pose(self, now: float | None = None) -> Pose:
        """The pose at ``now`` (default: the clock's now)."""
        now = self.clock.now() if now is None else now
        with self._lock:
            a, b, d = self._settle(now)
            moving = self._motion is not None
        return self._pose(a, b, d, moving, now)

    def _pose(self, a: str, b: str, d: float, moving: bool, now: float) -> Pose:
        pa, pb = self.building.place(a), self.building.place(b)
        e = self.building.edge(a, b) if a != b else 0.0
        f = d / e if e > 0 else 0.0
        near = pa if f <= 0.5 else pb
        return Pose(near.id, near.floor, pa.x + (pb.x - pa.x) * f, pa.y + (pb.y - pa.y) * f,
                    moving, now, self.building.z_of(pa.floor + (pb.floor - pa.floor) * f))

    @property
    def moving(self) -> bool:
        return self.pose().moving

    @property
    def arrival_time(self) -> float | None:
        """When the current trip ends, or None when idle."""
        with self._lock:
            self._settle(self.clock.now())
            return None if self._motion is None else self._motion.arrival

    # -- motion ----------------------------------------------------------------------
    def go_to(self, place: str) -> float:
        """Start a trip to ``place`` (replacing any trip under way); its arrival time."""
        self.building.place(place)
        now = self.clock.now()
        with self._lock:
            a, b, d = self._settle(now)
            if self._motion is not None:
                self._motion.stopped.set()
            legs = self._plan(a, b, d, place)
            self._motion = _Motion(place, legs, now, self.speed)
            if not legs:
                self._motion = None
                self._at = (place, place, 0.0)
                return now
            log.debug("trip to %s: %.1f m, arriving at %.1f", place,
                      self._motion.length, self._motion.arrival)
            return self._motion.arrival

    def _plan(self, a: str, b: str, d: float, goal: str) -> list[_Leg]:
        e = self.building.edge(a, b) if a != b else 0.0
        options = sorted({(d, a), (e - d, b)} if a != b else {(0.0, a)})
        best = min(((c + self.building.distance(n, goal), n, c) for c, n in options))
        _, start, cost = best
        legs = []
        if cost > 0:
            legs.append(_Leg(a, b, d, +1 if start == b else -1, cost))
        route = self.building.shortest_path(start, goal)
        for (u, v), c in zip(zip(route.places, route.places[1:]), route.legs):
            legs.append(_Leg(u, v, 0.0, +1, c))
        return legs

    def stop(self) -> Pose:
        """Stop where the robot is; a ``travel`` under way returns False."""
        now = self.clock.now()
        with self._lock:
            a, b, d = self._settle(now)
            if self._motion is not None:
                self._motion.stopped.set()
                self._motion = None
                log.info("stopped between %s and %s", a, b)
        return self._pose(a, b, d, False, now)

    def travel(self, place: str) -> bool:
        """Go to ``place`` and block (in the clock's time) until there: True on arrival,
        False when stopped or replaced by another trip first."""
        self.go_to(place)
        with self._lock:
            motion = self._motion
        if motion is None:
            return True
        while True:
            left = motion.arrival - self.clock.now()
            if motion.stopped.is_set():
                return False
            if left <= 0:
                break
            self.clock.wait(motion.stopped, left)
        with self._lock:
            self._settle(self.clock.now())
        return not motion.stopped.is_set()

    def wait_arrival(self, timeout: float = math.inf) -> bool:
        """Block until the current trip ends (True if it arrived, or nothing was under way)."""
        with self._lock:
            motion = self._motion
        if motion is None:
            return True
        end = self.clock.now() + timeout
        while not motion.stopped.is_set():
            now = self.clock.now()
            if now >= motion.arrival:
                return True
            if now >= end:
                return False
            self.clock.wait(motion.stopped, min(motion.arrival, end) - now)
        return False
