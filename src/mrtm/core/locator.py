"""The locator: resolves an indirect proxy (interface and method, no address) at call time.

Candidate order, for ``Locator.plan``:

1. A method taking a ``taskId`` (``cancelTask``) goes only to the robot that issued the
   task (``scheduler.task_robot``).
2. The local robot first, when it provides the interface.
3. Then the other robots in the registry that provide it with a matching fingerprint
   (drifted robots are left out), available before allocated, ties broken by robot id in
   string order (``"cobot1" < "cobot2"``).
4. A *booking* method (one with a ``start``/``end`` time window: escort, goto, startTour),
   and a quote for one (TourGuide.quote), never goes to an allocated robot, the local one included; with none left the caller
   gets ``NoProvider("no robot available for Escort.escort")`` (``CatalogueMismatch`` when
   the only robots offering it were built from another catalogue).
5. A booking made again for a robot that died (``after=`` that robot) tries the robots in
   the ring after it (mrtm.core.ring), the local one included, and that robot itself last:
   the guide that re-homes the dead guide's group is asked first for its tour.
6. A call naming a ``language`` (a tour for a Spanish-speaking group, a sentence in
   French) goes only to robots that speak it (their announce's ``languages``, the local
   robot's config); with none the caller gets ``NoProvider("no robot speaking 'es'
   available for TourGuide.startTour")``.
7. A call naming a ``guide`` (a tour booked with the guide whose quote won, mrtm.core.bids)
   goes only to that robot, when rules 2-6 leave it; else ``NoProvider("cobot2 is not
   available for TourGuide.startTour")``.

A ``CallPlan`` walks the candidates. The bridge moves to the next one only after
``mark_failed(robot, executed=False)``: the robot certainly did not perform the call (no
reply before its attempt deadline, or a refusal before doing anything). After a failure
with ``executed=True`` the plan stops, so a call is never performed twice.
"""
from __future__ import annotations

import logging
import threading
from typing import Callable, Iterable, Mapping

from .. import catalogue
from . import ring
from .calls import resolve_method
from .errors import CatalogueMismatch, MrtmError, NoProvider, Timeout, UnknownTask
from .languages import DEFAULT
from .registry import Registry
from .scheduler import task_robot

__all__ = ["Locator", "CallPlan", "is_booking", "task_argument", "resolve_method",
           "asked_language", "asked_guide"]

log = logging.getLogger(__name__)


def is_booking(m: catalogue.Method) -> bool:
    """A method that books the robot for a time window (and returns its task id)."""
    names = {f.name for f in m.args if f.type == "time"}
    return {"start", "end"} <= names and any(f.name == "taskId" for f in m.returns)


def for_free_robots(m: catalogue.Method) -> bool:
    """A method only a robot that is not allocated is asked: a booking, or a quote for
    one."""
    return is_booking(m) or m.each


def asked_language(m: catalogue.Method, args) -> str:
    """The language a call of ``m`` asks for ("" when it takes or names none)."""
    if args is None or not any(f.name == "language" for f in m.args):
        return ""
    return str(args.get("language") or "")


def asked_guide(m: catalogue.Method, args) -> str:
    """The robot a call of ``m`` names as the one to take it ("" when any may)."""
    if args is None or not any(f.name == "guide" for f in m.args):
        return ""
    return str(args.get("guide") or "")


def task_argument(m: catalogue.Method) -> str | None:
    """Name of the argument that names an existing task, if the method has one."""
    return next((f.name for f in m.args if f.name == "taskId"), None)


class CallPlan:
    """The ordered candidates of one call, and which of them may still be tried."""

    def __init__(self, qualname: str, candidates: Iterable[str], deadline: float | None = None):
        self.qualname = qualname
        self.candidates = tuple(candidates)
        self.deadline = deadline
        self._next = 0
        self._stopped = False
        self._failures: list[tuple[str, bool]] = []
        self._lock = threading.Lock()

    def next_candidate(self) -> str | None:
        """The next robot to try, or None when no more may be tried."""
        with self._lock:
            if self._stopped or self._next >= len(self.candidates):
                return None
            robot = self.candidates[self._next]
            self._next += 1
            return robot

    def mark_failed(self, robot: str, executed: bool) -> None:
        """Record that ``robot`` failed; with ``executed`` the plan stops for good."""
        with self._lock:
            self._failures.append((robot, executed))
            if executed:
                self._stopped = True
        log.debug("%s on %s failed (executed=%s)", self.qualname, robot, executed)

    @property
    def remaining(self) -> int:
        """How many candidates may still be tried."""
        with self._lock:
            return 0 if self._stopped else len(self.candidates) - self._next

    def attempt_deadline(self, now: float) -> float:
        """Deadline of the attempt just started by ``next_candidate``: the time left shared
        evenly between it and the candidates after it, so a dead robot still leaves time
        for the next one. Without a plan deadline: ``inf``."""
        if self.deadline is None:
            return float("inf")
        left = max(0.0, self.deadline - now)
        return now + left / max(1, self.remaining + 1)

    def error(self) -> MrtmError:
        """The error to give the caller once the plan is exhausted."""
        if not self.candidates:
            return NoProvider(f"no robot available for {self.qualname}")
        tried = ", ".join(r for r, _ in self._failures) or "none"
        return Timeout(f"{self.qualname}: no reply from {tried} before the deadline")


class Locator:
    """Resolves calls against a registry. ``local_provides`` is the set of interfaces this
    robot's own providers serve; ``local_available(now)`` tells whether it is allocated;
    ``local_languages`` what it speaks."""

    def __init__(self, registry: Registry, local_id: str,
                 local_provides: Iterable[str] = (),
                 local_available: Callable[[float], bool] = lambda now: True,
                 local_languages: Iterable[str] = DEFAULT):
        self.registry = registry
        self.local_id = local_id
        self.local_provides = frozenset(local_provides)
        self._local_available = local_available
        self.local_languages = frozenset(local_languages)

    def candidates(self, interface: str, method: str, now: float,
                   args: Mapping[str, object] | None = None,
                   after: str | None = None) -> list[str]:
        """Robot ids to try, best first; may be empty. Unknown names raise."""
        m = resolve_method(interface, method)
        booking = for_free_robots(m)
        language = asked_language(m, args)
        local = interface in self.local_provides and (
            not booking or self._local_available(now)) and (
            not language or language in self.local_languages)
        remote = [a for a in self.registry.providers_of(interface, method, now)
                  if a.robot_id != self.local_id and (a.available or not booking)
                  and (not language or language in a.languages)]
        remote.sort(key=lambda a: (not a.available, a.robot_id))
        order = ([self.local_id] if local else []) + [a.robot_id for a in remote]
        if after is not None:
            order = ring.after(order, after) + [r for r in order if r == after]
        key = task_argument(m)
        if key is not None and args is not None:
            owner = task_robot(str(args.get(key, "")))
            if owner is None:
                raise UnknownTask(f"{args.get(key)!r} is not a task id")
            order = [r for r in order if r == owner]
        guide = asked_guide(m, args)
        if guide:
            order = [r for r in order if r == guide]
        return order

    def plan(self, interface: str, method: str, now: float,
             args: Mapping[str, object] | None = None,
             deadline: float | None = None, after: str | None = None) -> CallPlan:
        """A CallPlan for the call; ``NoProvider`` when no robot can take it."""
        qualname = f"{interface}.{method}"
        order = self.candidates(interface, method, now, args, after)
        if not order:
            m = resolve_method(interface, method)
            key = task_argument(m)
            if key is not None and args is not None:
                raise NoProvider(f"robot {task_robot(str(args.get(key)))} holding task "
                                 f"{args.get(key)} is not available for {qualname}")
            drifted = [e.robot_id for e in self.registry.entries(now)
                       if qualname in e.mismatches]
            if drifted:
                raise CatalogueMismatch(f"no robot available for {qualname}: "
                                        f"{', '.join(drifted)} built from another catalogue")
            guide = asked_guide(m, args)
            if guide:
                raise NoProvider(f"{guide} is not available for {qualname}")
            language = asked_language(m, args)
            if language:
                raise NoProvider(f"no robot speaking {language!r} available for {qualname}")
            raise NoProvider(f"no robot available for {qualname}")
        return CallPlan(qualname, order, deadline)
