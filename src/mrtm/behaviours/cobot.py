"""A CoBot's Navigation, Escort and TourGuide behaviours over its simulated base.

Bookings go into the robot's ``Scheduler`` (time windows, no overlaps, task ids); a runner
thread carries each booking out when its window opens: ``goto`` travels to the place,
``escort`` goes to the elevator area of the room's floor, waits for the visitor and leads
them to the room, ``startTour`` goes to the meeting place and waits for the group.
``cancelTask`` frees the booking and stops it if it is under way (on a ROS robot that cancels
the ``move_base`` goal). The base is injected (``mrtm.robot.base.NavigationBase``): the
simulated one in-process by default, an action client on a CoBot.
"""
from __future__ import annotations

import logging
import threading
from typing import Callable

from mrtm.core.clock import Clock
from mrtm.core.deadlines import next_hop
from mrtm.core.errors import BadArguments, Overlap, UnknownPlace, UnknownTask
from mrtm.core.scheduler import Scheduler, Task
from mrtm.robot.base import NavigationBase
from mrtm.robot.building import Building
from mrtm.robot.escort import Escort, Phase
from mrtm.robot.sim import SimRobot

__all__ = ["CobotBehaviours", "drive_verdict", "TRAVELLING", "HOLDING", "GO", "WAIT", "BUSY"]

#: What a task under way is doing besides an escort's phases (to_meeting, waiting, leading).
TRAVELLING, HOLDING = "travelling", "holding"
#: What the robot's own tour guide may do (``drive_verdict``).
GO, WAIT, BUSY = "go", "wait", "busy"


def drive_verdict(kind: str, phase: str) -> str:
    """May the robot's own tour guide drive it while a task of ``kind`` is in ``phase``
    ('' when nothing is under way)? GO; WAIT while its tour is still on its way to meet the
    group; BUSY while an escort or a booked trip is under way."""
    if not kind or (kind == "tour" and phase == HOLDING):
        return GO
    return WAIT if kind == "tour" else BUSY


class _Hold:
    """A task under way that only waits (a tour holding its guide); cancel ends it."""

    def __init__(self, event: threading.Event):
        self._event = event

    def cancel(self) -> None:
        self._event.set()

    def visitor_arrived(self) -> None:
        raise UnknownTask("this task is a tour, not an escort")

log = logging.getLogger(__name__)


class CobotBehaviours:
    """The providers of one CoBot. ``on_change()`` is called when bookings or what a task
    under way is doing change. ``base`` moves the robot (default: a ``SimRobot`` at
    ``start_place``)."""

    def __init__(self, robot_id: str, building: Building, clock: Clock, start_place: str,
                 speed_mps: float = 1.0, visitor_wait_s: float = 300.0,
                 say: Callable[[str], None] | None = None,
                 base: NavigationBase | None = None):
        self.robot_id = robot_id
        self.building = building
        self.clock = clock
        self.base = base or SimRobot(building, clock, start_place, speed_mps)
        self.speed_mps = float(speed_mps)
        self.scheduler = Scheduler(robot_id)
        self.visitor_wait_s = visitor_wait_s
        self.say = say or (lambda text: log.info("%s: %s", robot_id, text))
        self.on_change: Callable[[], None] = lambda: None
        self.history: list[tuple[str, str, str]] = []     # (task id, kind, outcome)
        self._running: dict[str, Escort | None] = {}
        self._phase: tuple[str, str, str] = ("", "", "")     # task id, kind, phase
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="tasks")

    def start(self) -> "CobotBehaviours":
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()

    # -- the catalogue's behaviours ---------------------------------------------------

    def goto(self, place: str, start: float, end: float) -> dict:
        return {"taskId": self._book("goto", self._place(place), start, end).id}

    def escort(self, room: str, start: float, end: float) -> dict:
        return {"taskId": self._book("escort", self._place(room), start, end).id}

    def start_tour(self, startPlace: str, start: float, end: float, language: str = "",
                   guide: str = "") -> dict:
        # the language and the guide only chose this robot (mrtm.core.locator)
        place = self._place(startPlace)
        task = self._book("tour", place, start, end)
        return {"taskId": task.id, "meetPlace": place}

    def quote(self, startPlace: str, start: float, end: float, coverage: int) -> dict:
        """TourGuide.quote: this robot, ``coverage`` (its tour guide's, per mille), and when
        it can be at ``startPlace`` for a tour in ``start``-``end``: from where it is now,
        over the building's distances (elevators included) at its speed, leaving no
        earlier than ``start``. Overlap when a booking of its own is in that window."""
        place = self._place(startPlace)
        if not start < end:
            raise BadArguments(f"time window ends before it starts ({start} >= {end})")
        now = self.clock.now()
        for task in self.scheduler.upcoming(now):
            if task.overlaps(start, end):
                raise Overlap(f"{self.robot_id} is booked in that window by task {task.id}",
                              conflict=task.id)
        metres = self.building.distance(self.pose().place, place)
        return {"guide": self.robot_id, "coverage": int(coverage),
                "arrival": max(start, now) + metres / self.speed_mps}

    def cancel_task(self, taskId: str) -> dict:
        status = self.scheduler.cancel(taskId)
        with self._lock:
            under_way = taskId in self._running
            escort = self._running.pop(taskId, None)
        if escort is not None:
            escort.cancel()
        elif under_way:
            self.base.stop()
        self.history.append((taskId, "cancel", "cancelled"))
        self._changed()
        return {"status": status}

    def tour(self, task_id: str) -> Task:
        """The tour ``task_id`` while it is booked or under way; UnknownTask saying when it
        is over (and how it ended), not a tour, or not this robot's."""
        try:
            task = self.scheduler.get(task_id)
        except UnknownTask:
            ended = [(kind, outcome) for t, kind, outcome in self.history if t == task_id]
            if not ended:
                raise
            how = "it was cancelled" if ("cancel", "cancelled") in ended else \
                "its window is over" if any(k == "expired" for k, _ in ended) else ended[-1][1]
            raise UnknownTask(f"the tour {task_id} is over ({how})") from None
        if task.kind != "tour":
            raise UnknownTask(f"task {task_id} is {'an' if task.kind == 'escort' else 'a'} "
                              f"{task.kind}, not a tour")
        return task

    def meeting_place(self, task: Task, guide_at: str) -> str:
        """Where a visitor of tour ``task`` meets their group: its meeting place until the
        tour holds the robot there, then where the tour guide is (``guide_at``)."""
        active, _, phase = self.activity()
        return guide_at if active == task.id and phase == HOLDING else task.place

    def register_visitor(self, args: dict, deadline: float, guide) -> dict:
        """TourGuide.registerVisitor: the tour ``args["taskId"]`` must be this robot's and
        not over; then its tour guide takes the visitor (``guide(args, deadline)``: the
        guide's own service, given the next hop's deadline, ``mrtm.core.deadlines``), and
        the visitor is told where to meet the group."""
        task = self.tour(args["taskId"])
        got = guide(args, next_hop(deadline))
        return {"meetPlace": self.meeting_place(task, got["meetPlace"]),
                "heardBefore": int(got.get("heardBefore", 0))}

    def visitor_arrived(self, task_id: str) -> None:
        """The visitor of escort ``task_id`` is at the meeting place."""
        with self._lock:
            run = self._running.get(task_id)
        if run is None:
            self.scheduler.get(task_id)   # UnknownTask when there is no such booking
            raise UnknownTask(f"escort {task_id} has not reached its meeting place yet")
        run.visitor_arrived()

    # -- state ------------------------------------------------------------------------

    def available(self) -> bool:
        return self.scheduler.is_available(self.clock.now())

    def pose(self):
        return self.base.pose()

    def tasks(self) -> list[Task]:
        return self.scheduler.tasks()

    def activity(self) -> tuple[str, str, str]:
        """(task id, kind, phase) of the task under way; empty strings when idle."""
        with self._lock:
            return self._phase

    def _enter(self, task: Task | None, phase: str) -> None:
        with self._lock:
            self._phase = (task.id, task.kind, phase) if task else ("", "", "")
        self._changed()

    # -- internals --------------------------------------------------------------------

    def _place(self, name: str) -> str:
        if name not in self.building:
            raise UnknownPlace(f"{name!r} is not a place in {self.building.name}")
        return self.building.place(name).id

    def _book(self, kind: str, place: str, start: float, end: float) -> Task:
        task = self.scheduler.book(kind, place, start, end, now=self.clock.now())
        self._changed()
        return task

    def _changed(self) -> None:
        self._wake.set()
        try:
            self.on_change()
        except Exception:  # a listener's bug must not undo a booking
            log.exception("on_change listener")

    def _running_ids(self) -> set[str]:
        with self._lock:
            return set(self._running)

    def _run(self) -> None:
        while not self._stop.is_set():
            now = self.clock.now()
            for task in self.scheduler.prune(now):
                self.history.append((task, "expired", "window over"))
                self._changed()
            due = [t for t in self.scheduler.tasks() if t.start <= now
                   and t.id not in self._running_ids()]
            if due and not self._running_ids():
                self._execute(due[0])
            upcoming = [t.start - now for t in self.scheduler.tasks() if t.start > now]
            self._wake.clear()
            self.clock.wait(self._wake, min(upcoming + [1.0]))

    def _execute(self, task: Task) -> None:
        escort = None
        if task.kind == "escort":
            def on_phase(phase: Phase) -> None:
                if phase is not Phase.DONE:
                    self._enter(task, phase.value)
            escort = Escort(self.base, task.place, self.visitor_wait_s, self.say, on_phase)
        with self._lock:
            self._running[task.id] = escort
        log.info("%s: starting %s %s to %s", self.robot_id, task.kind, task.id, task.place)
        try:
            if escort is not None:
                outcome = escort.run().outcome.value
            else:
                self._enter(task, TRAVELLING)
                arrived = self.base.travel(task.place)
                outcome = "arrived" if arrived else "stopped"
                if arrived and task.kind == "tour":
                    # the guide is held for the tour's window, or until it is cancelled
                    self.say(f"I am {self.robot_id}, your guide; I am waiting at {task.place}.")
                    cancelled = threading.Event()
                    with self._lock:
                        self._running[task.id] = _Hold(cancelled)
                    self._enter(task, HOLDING)
                    self.clock.wait(cancelled, task.end - self.clock.now())
                    outcome = "cancelled" if cancelled.is_set() else "tour window over"
        finally:
            with self._lock:
                self._running.pop(task.id, None)
                self._phase = ("", "", "")
        self.history.append((task.id, task.kind, outcome))
        try:
            self.scheduler.finish(task.id)
        except UnknownTask:
            pass    # cancelled while it ran
        self._changed()
