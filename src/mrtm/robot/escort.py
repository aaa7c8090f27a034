"""The escort behaviour's logic (paper §6.1), over a robot base (``NavigationBase``).

An escort to a room goes to the elevator area on the room's floor, waits there for the
visitor (who tells the robot they have arrived: ``visitor_arrived()``) up to a timeout, then
leads the visitor to the room. ``cancel()`` from another thread stops it at any phase.
"""
from __future__ import annotations

import enum
import logging
import threading
from dataclasses import dataclass
from typing import Callable

from .base import NavigationBase

__all__ = ["Phase", "Outcome", "EscortResult", "Escort"]

log = logging.getLogger(__name__)


class Phase(enum.Enum):
    IDLE = "idle"
    TO_MEETING = "to_meeting"
    WAITING = "waiting"
    LEADING = "leading"
    DONE = "done"


class Outcome(enum.Enum):
    DELIVERED = "delivered"          # visitor led to the room
    NO_VISITOR = "no_visitor"        # nobody came before the timeout
    CANCELLED = "cancelled"


@dataclass(frozen=True)
class EscortResult:
    outcome: Outcome
    room: str
    meeting_place: str
    waited_s: float                  # simulated seconds spent waiting for the visitor
    finished_at: float


class Escort:
    """One escort run. ``say`` (optional) is called with what the robot would say,
    ``on_phase`` (optional) with each phase it enters."""

    def __init__(self, robot: NavigationBase, room: str, wait_timeout_s: float = 300.0,
                 say: Callable[[str], None] | None = None,
                 on_phase: Callable[[Phase], None] | None = None):
        building = robot.building
        self.robot = robot
        self.room = building.place(room).id
        self.meeting_place = building.elevator(building.place(room).floor)
        self.wait_timeout_s = wait_timeout_s
        self._say = say or (lambda text: None)
        self._on_phase = on_phase or (lambda phase: None)
        self._wake = threading.Event()
        self._visitor = threading.Event()
        self._cancelled = threading.Event()
        self._lock = threading.Lock()
        self._phase = Phase.IDLE

    @property
    def phase(self) -> Phase:
        with self._lock:
            return self._phase

    def _enter(self, phase: Phase) -> None:
        with self._lock:
            self._phase = phase
        log.debug("escort to %s: %s", self.room, phase.value)
        self._on_phase(phase)

    def visitor_arrived(self) -> None:
        """The visitor is at the meeting place (before the robot is, too)."""
        self._visitor.set()
        self._wake.set()

    def cancel(self) -> None:
        """Stop the escort; ``run`` returns CANCELLED."""
        self._cancelled.set()
        self._wake.set()
        self.robot.stop()

    def run(self) -> EscortResult:
        """Carry the escort out; blocks in the robot clock's time."""
        clock = self.robot.clock
        waited = 0.0
        self._enter(Phase.TO_MEETING)
        if not self._cancelled.is_set() and self.robot.travel(self.meeting_place):
            self._enter(Phase.WAITING)
            self._say(f"I am waiting for you at {self.meeting_place}.")
            t0 = clock.now()
            end = t0 + self.wait_timeout_s
            while not (self._visitor.is_set() or self._cancelled.is_set()):
                left = end - clock.now()
                if left <= 0:
                    break
                self._wake.clear()
                if self._visitor.is_set() or self._cancelled.is_set():
                    break
                clock.wait(self._wake, left)
            waited = clock.now() - t0
            if self._visitor.is_set() and not self._cancelled.is_set():
                self._enter(Phase.LEADING)
                self._say(f"Please follow me to {self.room}.")
                if self.robot.travel(self.room) and not self._cancelled.is_set():
                    self._say(f"Here is {self.room}.")
                    return self._finish(Outcome.DELIVERED, waited)
            elif not self._cancelled.is_set():
                self._say("Nobody came; I am leaving.")
                return self._finish(Outcome.NO_VISITOR, waited)
        return self._finish(Outcome.CANCELLED, waited)

    def _finish(self, outcome: Outcome, waited: float) -> EscortResult:
        self._enter(Phase.DONE)
        log.info("escort to %s: %s", self.room, outcome.value)
        return EscortResult(outcome, self.room, self.meeting_place, waited,
                            self.robot.clock.now())
