"""The booking keeper of an MRTM: the bookings it made for its callers move on when their
robot dies, and a robot back from the dead drops what was booked again elsewhere.

Every ``period`` (a tenth of the lease, at most a quarter second) the keeper reads the
registry: a robot's availability tells when its bookings of ours are done
(``mrtm.core.bookings``); a booking under way whose robot is no longer in the registry (its
lease ran out) is booked again through this MRTM, with the same arguments and its window's
start moved to now, on the first free robot in the ring after the dead one (the guide that
re-homes its group, mrtm.core.ring): one lease plus one call after the robot went silent.
Without a free robot it waits, tried again every period until its window ends. The tasks
it replaced are announced (``Announce.superseded``); a robot whose own task is among them
cancels it locally. ``on_change(booking)`` hears of every change; the table goes out on
MRTM_BOOKINGS at every change and every REPUBLISH_S while it holds any.
"""
from __future__ import annotations

import logging
import threading

from mrtm import catalogue
from mrtm.core.bookings import Booking, Bookings
from mrtm.core.errors import MrtmError, Timeout, UnknownTask
from mrtm.core.scheduler import task_robot
from mrtm.teambus import channels
from mrtm.wire import collab_codec

__all__ = ["BookingKeeper", "CANCEL_VIA"]

log = logging.getLogger(__name__)

#: The local cancel a superseded task goes through (a CoBot's cancelTask frees any task).
CANCEL_VIA = (("Escort", "cancelTask"), ("Navigation", "cancelTask"))
#: The bookings table goes out at every change and then this often while it holds any.
REPUBLISH_S = 5.0


class BookingKeeper:
    """Keeps the bookings of ``mrtm`` (a mrtm.bridge.mrtm.Mrtm)."""

    def __init__(self, mrtm, period: float | None = None):
        self.mrtm = mrtm
        self.period = period or min(0.25, mrtm.config.lease_s / 10)
        self.bookings = Bookings(on_change=self._changed)
        self.on_change = None
        self._dropped: set[str] = set()       # superseded tasks of ours already cancelled
        self._publish_due = float("inf")      # the table goes out at a change, then every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True,
                                        name=f"bookings-{mrtm.me}")

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(2)

    def made(self, m: catalogue.Method, args, reply, robot: str, caller: str = "") -> None:
        """A booking call of ours succeeded on ``robot``."""
        now = self.mrtm.clock.now()
        self.bookings.made(m.qualname, dict(args), str(reply["taskId"]), robot,
                           float(args["start"]), float(args["end"]), now, caller)

    def _changed(self, b: Booking) -> None:
        self.mrtm.announce_soon()
        self._publish_due = 0.0
        if self.on_change is not None:
            self.on_change(b)

    def publish_soon(self) -> None:
        """Send the table at the next round (a newcomer probed the team)."""
        self._publish_due = 0.0

    def publish(self) -> None:
        """The bookings table on the team bus (MRTM_BOOKINGS)."""
        now = self.mrtm.clock.now()
        self.mrtm.transport.publish(channels.BOOKINGS, collab_codec.encode_bookings(
            self.mrtm.me, int(now * 1e6), self.bookings.rows()))
        self._publish_due = now + REPUBLISH_S

    # -- the loop ---------------------------------------------------------------------
    def _run(self) -> None:
        while not self._stop.wait(self.period):
            try:
                self.tick()
            except Exception:               # keep keeping whatever one round did
                log.exception("booking keeper")

    def tick(self) -> None:
        now = self.mrtm.clock.now()
        entries = {e.robot_id: e.announce for e in self.mrtm.registry.entries(now)}
        for robot, a in entries.items():
            self.bookings.robot_state(robot, a.available, now)
            for task in a.superseded:
                if task_robot(task) == self.mrtm.me and task not in self._dropped:
                    self._drop(task, robot)
        for b in self.bookings.orphans(lambda r: r in entries or r == self.mrtm.me, now):
            self._rebook(b, now)
        self.bookings.sweep(now)
        if now >= self._publish_due and self.bookings.rows():
            self.publish()

    def _rebook(self, b: Booking, now: float) -> None:
        interface, method = b.qualname.split(".")
        args = {**b.args, "start": max(b.start, now), "end": b.end}
        if "guide" in args:         # the guide it named is the one that died: any other
            args["guide"] = ""
        try:
            reply = self.mrtm.call(interface, method, args, keep=False, after=b.robot)
        except Timeout as exc:      # it may have booked: asked again next round, not another
            self.bookings.waiting(b, f"no answer from the robot asked ({exc})", now)
            return
        except MrtmError as exc:
            self.bookings.waiting(b, f"no robot is free ({type(exc).__name__}: {exc})", now)
            return
        task = str(reply["taskId"])
        self.bookings.rebooked(b, task, task_robot(task) or "?", self.mrtm.clock.now())

    def _drop(self, task: str, holder: str) -> None:
        """``holder`` booked ``task`` of ours again elsewhere: it must not run here."""
        for interface, method in CANCEL_VIA:
            if interface in self.mrtm.providers:
                try:
                    self.mrtm._run_local(catalogue.method(interface, method),
                                         {"taskId": task}, self.mrtm.clock.now() + 2.0)
                    log.warning("%s: %s booked %s again elsewhere; cancelled here",
                                self.mrtm.me, holder, task)
                except UnknownTask:
                    pass
                except MrtmError as exc:
                    log.warning("%s: superseded %s not cancelled: %s", self.mrtm.me, task, exc)
                    return
                break
        self._dropped.add(task)
