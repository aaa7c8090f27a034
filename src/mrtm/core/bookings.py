"""The bookings a robot's MRTM made for its callers, and what becomes of them when the
booked robot dies (Tank's MRTM for its visitors).

``made(...)`` records a booking call that succeeded on another robot (escort, goto or
startTour: a time window). A booking is *under way* until its work is done: the booked
robot was seen allocated and is available again (it finished or cancelled), the window
ended, or the caller cancelled it. ``orphans(alive, now)`` are the bookings under way whose
robot left the registry (its lease expired): each is booked again (``rebook``) on another
robot with the same arguments, the window's start moved to now, by this MRTM alone (it is
the booking's holder), so never twice. The task it replaces is *superseded*: this MRTM
announces it (``superseded()``), and the old robot, should it come back, cancels it rather
than run it.

When no robot is free the booking *waits* (its reason says why) and is tried again until its
window ends, then it is *given up*, with a reason. ``rows()`` is the table ``mrtm-team
bookings`` and the interface show: every booking with its current robot and state.
"""
from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field, replace

__all__ = ["Booking", "Bookings", "UNDER_WAY", "WAITING", "DONE", "CANCELLED", "GIVEN_UP"]

log = logging.getLogger(__name__)

UNDER_WAY, WAITING, DONE, CANCELLED, GIVEN_UP = ("under_way", "waiting", "done", "cancelled",
                                                 "given_up")
#: How long a finished booking stays in the table (and a superseded task announced).
KEEP_S = 600.0


@dataclass(frozen=True)
class Booking:
    """One booking, under the id of its first task; ``task``/``robot`` are the current."""
    id: str
    qualname: str
    args: dict
    task: str
    robot: str
    start: float
    end: float
    state: str = UNDER_WAY
    reason: str = ""
    caller: str = ""                   # whose booking it is (the app on this robot)
    tasks: tuple[str, ...] = ()        # every task it had, the current last
    seen_allocated: bool = False
    changed: float = 0.0
    unreached: bool = False            # cancelled while its robot could not be reached

    @property
    def place(self) -> str:
        return str(self.args.get("room") or self.args.get("place")
                   or self.args.get("startPlace") or "")


@dataclass
class Bookings:
    """Thread-safe. ``on_change(booking)`` is called after every change."""
    on_change: object = None
    _items: dict = field(default_factory=dict)         # booking id -> Booking
    _by_task: dict = field(default_factory=dict)       # task id -> booking id
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def made(self, qualname: str, args: dict, task: str, robot: str, start: float,
             end: float, now: float, caller: str = "") -> Booking:
        b = Booking(task, qualname, dict(args), task, robot, start, end, caller=caller,
                    tasks=(task,), changed=now)
        with self._lock:
            self._items[b.id] = b
            self._by_task[task] = b.id
        self._changed(b)
        return b

    def get(self, task_or_id: str) -> Booking | None:
        with self._lock:
            return self._items.get(self._by_task.get(task_or_id, task_or_id))

    def current_task(self, task: str) -> str:
        """The task a (possibly superseded) task id stands for now."""
        b = self.get(task)
        return b.task if b is not None else task

    def cancelled(self, task: str, now: float, reached: bool = True) -> None:
        """The caller cancelled it; not ``reached``: its robot could not be told, so its
        task is announced superseded too (the robot, back, drops it)."""
        self._set(task, now, state=CANCELLED, unreached=not reached,
                  reason="cancelled by the caller" + ("" if reached else
                                                      "; its robot was not reachable"))

    def robot_state(self, robot: str, available: bool, now: float) -> None:
        """What ``robot`` announces: allocated while it holds a booking; available again
        after it was seen allocated, its bookings of ours are done."""
        for b in self.rows(states=(UNDER_WAY,)):
            if b.robot != robot:
                continue
            if not available and not b.seen_allocated:
                self._set(b.id, now, seen_allocated=True)
            elif available and b.seen_allocated:
                self._set(b.id, now, state=DONE, reason=f"{robot} is free again")

    def orphans(self, alive, now: float) -> list[Booking]:
        """Bookings to book again: under way on a robot no longer alive, or waiting."""
        out = []
        for b in self.rows(states=(UNDER_WAY, WAITING)):
            if now >= b.end:
                self._set(b.id, now, state=GIVEN_UP if b.state == WAITING else DONE,
                          reason=(f"no robot was free before the window ended ({b.reason})"
                                  if b.state == WAITING else "its window ended"))
            elif b.state == WAITING or not alive(b.robot):
                out.append(b)
        return out

    def rebooked(self, b: Booking, task: str, robot: str, now: float) -> Booking:
        log.warning("booking %s (%s to %s) moved from %s to %s as %s", b.id, b.qualname,
                    b.place, b.robot, robot, task)
        with self._lock:
            self._by_task[task] = b.id
        return self._set(b.id, now, task=task, robot=robot, state=UNDER_WAY,
                         reason=f"{b.robot} was lost; re-booked on {robot}",
                         tasks=b.tasks + (task,), seen_allocated=False)

    def waiting(self, b: Booking, reason: str, now: float) -> Booking:
        if b.state == WAITING and b.reason == reason:
            return b
        log.warning("booking %s (%s to %s) waits: %s", b.id, b.qualname, b.place, reason)
        return self._set(b.id, now, state=WAITING, reason=reason)

    def superseded(self, now: float) -> tuple[str, ...]:
        """Task ids replaced by another (their robot, back, must not run them)."""
        return tuple(sorted(t for b in self.rows() if now - b.changed < KEEP_S
                            for t in (b.tasks if b.unreached else b.tasks[:-1])))

    def rows(self, states=None) -> list[Booking]:
        with self._lock:
            items = sorted(self._items.values(), key=lambda b: (b.start, b.id))
        return [b for b in items if states is None or b.state in states]

    def sweep(self, now: float) -> None:
        with self._lock:
            for bid in [i for i, b in self._items.items()
                        if b.state not in (UNDER_WAY, WAITING) and now - b.changed > KEEP_S]:
                for t in self._items.pop(bid).tasks:
                    self._by_task.pop(t, None)

    def _set(self, task_or_id: str, now: float, **changes) -> Booking | None:
        with self._lock:
            bid = self._by_task.get(task_or_id, task_or_id)
            b = self._items.get(bid)
            if b is None:
                return None
            b = self._items[bid] = replace(b, changed=now, **changes)
        self._changed(b)
        return b

    def _changed(self, b: Booking) -> None:
        if self.on_change is not None:
            try:
                self.on_change(b)
            except Exception:           # a listener's fault never stops the keeper
                log.exception("booking listener")
