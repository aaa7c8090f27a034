"""A CoBot's scheduler: bookings of escort, goto and tour tasks in time windows.

Windows are half-open, ``[start, end)`` in epoch seconds (a ``datetime`` is converted; a
naive one is UTC), so a booking may start exactly when another ends. Overlapping bookings
are refused with ``Overlap`` naming the conflicting task. Task ids are
``"<robot_id>:<boot>-<n>"``: ``task_robot`` reads the robot back, so a ``cancelTask`` can be
routed to the robot that holds the task, and a restarted robot never reuses an id.

A robot is *available* (not allocated) while it holds no booking that has not ended yet.
"""
from __future__ import annotations

import itertools
import logging
import re
import secrets
import threading
from dataclasses import dataclass
from datetime import datetime, timezone

from .errors import BadArguments, Overlap, UnknownTask, OK

__all__ = ["KINDS", "Task", "Scheduler", "task_robot", "to_epoch"]

log = logging.getLogger(__name__)

KINDS = ("escort", "goto", "tour")


def to_epoch(t: float | datetime) -> float:
    """Epoch seconds of a float or a datetime (naive means UTC)."""
    if isinstance(t, datetime):
        if t.tzinfo is None:
            t = t.replace(tzinfo=timezone.utc)
        return t.timestamp()
    if isinstance(t, bool) or not isinstance(t, (int, float)):
        raise BadArguments(f"not a time: {t!r}")
    return float(t)


_TASK_ID = re.compile(r"([^:]+):[^:]+")


def task_robot(task_id: str) -> str | None:
    """The robot id a task id was issued by; None when it is not a task id (one colon,
    something either side)."""
    m = _TASK_ID.fullmatch(str(task_id))
    return m.group(1) if m else None


@dataclass(frozen=True)
class Task:
    """One booking."""
    id: str
    kind: str
    place: str
    start: float
    end: float

    def overlaps(self, start: float, end: float) -> bool:
        return self.start < end and start < self.end

    def active(self, now: float) -> bool:
        return self.start <= now < self.end


class Scheduler:
    """Thread-safe bookings of one robot."""

    def __init__(self, robot_id: str, boot: str | None = None):
        if not robot_id or ":" in robot_id:
            raise ValueError(f"bad robot id {robot_id!r}")
        if boot is not None and ":" in boot:
            raise ValueError(f"bad boot {boot!r}")
        self.robot_id = robot_id
        self._boot = boot or secrets.token_hex(3)
        self._counter = itertools.count(1)
        self._tasks: dict[str, Task] = {}
        self._lock = threading.Lock()

    def book(self, kind: str, place: str, start: float | datetime, end: float | datetime,
             now: float | None = None) -> Task:
        """Book a task; ``Overlap`` names the task it collides with. With ``now``, a window
        that has already ended is refused."""
        if kind not in KINDS:
            raise BadArguments(f"unknown task kind {kind!r}; one of {', '.join(KINDS)}")
        if not place:
            raise BadArguments("a booking needs a place")
        start, end = to_epoch(start), to_epoch(end)
        if not start < end:
            raise BadArguments(f"time window ends before it starts ({start} >= {end})")
        if now is not None and end <= now:
            raise BadArguments("time window is already over")
        with self._lock:
            for task in sorted(self._tasks.values(), key=lambda t: t.start):
                if (now is None or task.end > now) and task.overlaps(start, end):
                    raise Overlap(f"{self.robot_id} is booked in that window by task "
                                  f"{task.id} ({task.kind} to {task.place})", conflict=task.id)
            task = Task(f"{self.robot_id}:{self._boot}-{next(self._counter)}",
                        kind, place, start, end)
            self._tasks[task.id] = task
        log.info("booked %s: %s to %s", task.id, kind, place)
        return task

    def cancel(self, task_id: str) -> int:
        """Free a booking; returns status 0. ``UnknownTask`` when there is none."""
        with self._lock:
            if self._tasks.pop(task_id, None) is None:
                raise UnknownTask(f"{self.robot_id} has no task {task_id!r}")
        log.info("cancelled %s", task_id)
        return OK

    def finish(self, task_id: str) -> int:
        """Mark a task done, freeing its booking; as ``cancel``."""
        return self.cancel(task_id)

    def get(self, task_id: str) -> Task:
        with self._lock:
            task = self._tasks.get(task_id)
        if task is None:
            raise UnknownTask(f"{self.robot_id} has no task {task_id!r}")
        return task

    def tasks(self) -> list[Task]:
        """Every booking held, by start time."""
        with self._lock:
            return sorted(self._tasks.values(), key=lambda t: (t.start, t.id))

    def current(self, now: float) -> Task | None:
        """The task whose window contains ``now``."""
        return next((t for t in self.tasks() if t.active(now)), None)

    def upcoming(self, now: float) -> list[Task]:
        """The bookings that have not ended yet, by start time."""
        return [t for t in self.tasks() if t.end > now]

    def is_available(self, now: float) -> bool:
        """True while no booking is current or still to come."""
        return not self.upcoming(now)

    def prune(self, now: float) -> list[str]:
        """Drop the bookings that have ended; their ids."""
        with self._lock:
            done = [i for i, t in self._tasks.items() if t.end <= now]
            for i in done:
                del self._tasks[i]
        return done
