"""The Multi-Robot Task Module (paper §4): behaviour location transparency.

A caller on the robot asks ``Mrtm.call(interface, method, args)``; the locator picks the
robot (this one first, then an available one), and the call runs on a local provider or
goes over the team bus to that robot's MRTM. The registry is soft state from announces.
"""
from __future__ import annotations

import logging
import random
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Mapping, Protocol

from mrtm import catalogue
from mrtm.teambus import channels
from mrtm.bridge.config import BridgeConfig, ConfigError
from mrtm.bridge.rpc import NotAccepted, RpcEndpoint
from mrtm.core import bids
from mrtm.core.calls import IdGenerator, Reply, Request
from mrtm.core.clock import Clock, WallClock
from mrtm.core.deadlines import next_hop, of_call
from mrtm.core.errors import Busy, MrtmError, NoProvider, ProviderFailed, Timeout, clip
from mrtm.core.locator import Locator, is_booking, resolve_method, task_argument
from mrtm.core.scheduler import task_robot
from mrtm.bridge.keeper import BookingKeeper
from mrtm.core.registry import Announce, Position, Registry
from mrtm.wire.listeners import TeamListener
from mrtm.wire import codec

__all__ = ["Mrtm", "Provider"]

#: Probes within this many seconds of each other are answered by one announce.
PROBE_ANSWER_SPACING_S = 0.02
#: A probe is answered after a random delay of up to this much per robot in the registry
#: (at most half an announce period): a team's answers to a newcomer come spread over time,
#: about 1 / PROBE_SPREAD_PER_ROBOT_S a second, not all at once.
PROBE_SPREAD_PER_ROBOT_S = 0.01
#: How long after start-up the answers to this robot's probe are waited for.
PROBE_SETTLE_S = 0.25
#: Every this many announces one lists each method's fingerprint (and the first, and an
#: answer to a probe); the others carry the catalogue's alone (mrtm.core.registry).
FULL_EVERY = 5

log = logging.getLogger(__name__)


class Provider(Protocol):
    """A behaviour this robot performs: ``(method, args, deadline) -> result``."""

    def __call__(self, m: catalogue.Method, args: Mapping, deadline: float) -> Mapping: ...


class Mrtm:
    """One robot's MRTM on the team bus ``transport``. ``providers`` maps interface
    names to the robot's own providers; ``sealer`` is the team bus's (``TeamBus.sealer``)."""

    def __init__(self, config: BridgeConfig, transport, providers: Mapping[str, Provider],
                 clock: Clock | None = None, sealer=None):
        missing = set(config.providers) - set(providers)
        if missing:
            raise ConfigError(f"{config.source}: no provider object for {sorted(missing)}")
        self.config = config
        self.me = config.robot
        self.transport = transport
        self.providers = dict(providers)
        self.clock = clock or WallClock()
        self.counters = transport.counters
        self.registry = Registry(codec.wire_fingerprints())
        self.locator = Locator(self.registry, self.me, self.providers,
                               lambda now: self._available, config.languages)
        self.rpc = RpcEndpoint(transport, self.me, clock=self.clock, counters=self.counters,
                               sealer=sealer)
        self._ids = IdGenerator(self.me)
        self._available = True
        self._position = Position()
        self._seq = 0
        self._full_next = True
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._registry_changed = threading.Event()
        self._started = float("inf")
        self._due = 0.0                    # when the announcer announces next
        self.probe_spread_per_robot_s = PROBE_SPREAD_PER_ROBOT_S
        self._thread = threading.Thread(target=self._announcer, daemon=True,
                                        name=f"announce-{self.me}")
        self.on_change: Callable[[], None] | None = None
        self.keeper = BookingKeeper(self)
        self._each_pool: ThreadPoolExecutor | None = None

    # -- life cycle -------------------------------------------------------------------

    def start(self) -> "Mrtm":
        self._started = self.clock.now()
        self.rpc.serve(self._serve)
        self.team_listener = TeamListener(self.transport, me=self.me, clock=self.clock.now,
                                          on_change=self._changed, registry=self.registry)
        self.transport.subscribe(channels.PROBE, self._on_probe)
        self._thread.start()
        self.keeper.start()
        self.transport.publish(channels.PROBE, codec.encode_probe(self.me, self._utime()))
        return self

    def stop(self) -> None:
        """Leave the team: a lease-0 announce removes this robot from every registry."""
        self._stop.set()
        self._wake.set()
        self.keeper.stop()
        if self._thread.is_alive():
            self._thread.join(2)
        try:
            self.transport.publish(channels.ANNOUNCE, codec.encode_announce(
                self._announce(), self._utime(), leaving=True))
        except Exception:  # the bus may already be gone at shutdown
            log.debug("leaving announce not sent", exc_info=True)
        if self._each_pool is not None:
            self._each_pool.shutdown(wait=False, cancel_futures=True)
        self.rpc.close()

    def wait_for(self, interface: str, timeout: float = 10.0, robot: str | None = None) -> bool:
        """Wait until some robot (or ``robot``) offers ``interface`` in the registry."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if any(robot in (None, e.robot_id) and interface in e.announce.provides
                   for e in self.registry.entries(self.clock.now())):
                return True
            time.sleep(0.02)
        return False

    # -- state this robot announces ---------------------------------------------------

    def set_state(self, available: bool | None = None, position: Position | None = None):
        """Update what this robot announces; a change of availability goes out at once."""
        with self._lock:
            changed = available is not None and available != self._available
            if available is not None:
                self._available = available
            if position is not None:
                self._position = position
        if changed:
            self.announce_now()

    def announce_soon(self, within: float = 0.0) -> None:
        """Announce at the announcer's next turn, or ``within`` seconds (what this robot
        announces changed, or a probe asks for it)."""
        with self._lock:
            self._due = min(self._due, self.clock.now() + within)
        self._wake.set()

    def announce_now(self) -> None:
        self.transport.publish(channels.ANNOUNCE,
                               codec.encode_announce(self._announce(), self._utime()))

    def _announce(self) -> Announce:
        """The next announce: in full (every method's fingerprint) at start, every
        FULL_EVERY announces and after a probe; compact (the catalogue's only) otherwise,
        which a robot of the same catalogue needs no more than (mrtm.core.registry)."""
        with self._lock:
            self._seq += 1
            full = self._full_next or self._seq % FULL_EVERY == 1
            self._full_next = False
            return Announce(self.me, self.config.kind, frozenset(self.providers),
                            self._available, self._position, self._seq, self.config.lease_s,
                            codec.wire_fingerprints(self.providers) if full else {},
                            catalogue.catalogue_fingerprint(),
                            self.keeper.bookings.superseded(self.clock.now()),
                            self.config.languages)

    def _announcer(self) -> None:
        while not self._stop.is_set():
            try:
                with self._lock:
                    self._due = self.clock.now() + self.config.announce_period_s
                self.announce_now()
                self.rpc.sweep()
                for robot in self.registry.expire(self.clock.now()):
                    log.info("%s: %s left the team (lease expired)", self.me, robot)
                    self._changed()
            except Exception:  # keep announcing whatever one round did
                log.exception("announce round")
            while not self._stop.is_set() and (left := self._due - self.clock.now()) > 0:
                self._wake.wait(left)
                self._wake.clear()

    def _on_probe(self, channel: str, data: bytes) -> None:
        try:
            kind, probe = codec.decode(data)
        except codec.DecodeError as exc:
            self.counters.drop(exc.reason)
            return
        if kind == "probe" and probe.robot != self.me:
            # the announcer answers, a random while later in a larger team; a burst of
            # probes is one announce
            spread = min(self.config.announce_period_s / 2, self.probe_spread_per_robot_s
                         * (len(self.registry.entries(self.clock.now())) + 1))
            with self._lock:
                self._full_next = True          # a newcomer: it may be of another catalogue
            self.announce_soon(PROBE_ANSWER_SPACING_S + random.uniform(0.0, spread))
            self.keeper.publish_soon()

    def _changed(self) -> None:
        self._registry_changed.set()
        if self.on_change is not None:
            self.on_change()

    def _utime(self) -> int:
        return int(self.clock.now() * 1e6)

    # -- calls ------------------------------------------------------------------------

    def call(self, interface: str, method: str, args: Mapping,
             deadline: float | None = None, caller: str = "", keep: bool = True,
             after: str | None = None) -> dict:
        """Invoke ``interface.method`` wherever it runs; MrtmError when it cannot.
        ``deadline``: the caller's, absolute on this MRTM's clock (default: now plus the
        config's deadline of the method); the provider gets the next hop's
        (``mrtm.core.deadlines``). A booking made on another robot is kept
        (mrtm.bridge.keeper: booked again should that robot die; ``keep=False`` and
        ``after=`` the dead robot for the keeper's own calls); a call naming a task names
        the one its booking has now."""
        m = resolve_method(interface, method)
        codec.check_args(m, args)
        if m.each:
            return self._best_quote(m, args, deadline)
        if task_argument(m):          # a task that moved to another robot is asked there
            first = str(args["taskId"])
            args = {**args, "taskId": self.keeper.bookings.current_task(first)}
        if task_argument(m) and m.name == "cancelTask":
            try:
                result = self._call(m, interface, method, args, deadline, after)
            except NoProvider:   # its robot is gone: not to be booked again, nor run
                self.keeper.bookings.cancelled(first, self.clock.now(), reached=False)
                raise
            self.keeper.bookings.cancelled(first, self.clock.now())
            return result
        result = self._call(m, interface, method, args, deadline, after)
        robot = task_robot(str(result.get("taskId", ""))) if is_booking(m) else None
        if keep and robot and robot != self.me:
            self.keeper.made(m, args, result, robot, caller)
        return result

    def _call(self, m, interface: str, method: str, args: Mapping,
              deadline: float | None, after: str | None = None) -> dict:
        deadline = of_call(self.clock.now(), self.config.deadline(m), deadline)
        plan = self._plan(interface, method, args, deadline, after)
        booking = is_booking(m)
        refusals = []
        while (robot := plan.next_candidate()) is not None:
            try:
                # the last robot to try, and the robot asked for a booking, get the
                # request resent until the deadline
                return self._ask_one(m, robot, args, deadline,
                                     plan.attempt_deadline(self.clock.now()),
                                     to_the_end=plan.remaining == 0 or booking)
            except NotAccepted as exc:
                if booking:
                    # its acks may all have been lost after it booked: asking another robot
                    # could book the visitor twice
                    raise Timeout(f"{robot} did not answer {m.qualname} before the deadline "
                                  "(not asked elsewhere: it may hold the booking)") from None
                log.info("%s: %s on %s: %s; trying the next provider", self.me,
                         m.qualname, robot, exc)
                plan.mark_failed(robot, executed=False)
                refusals.append(f"{robot}: no answer")
            except Busy as exc:          # refused before doing anything: try the next
                plan.mark_failed(robot, executed=False)
                refusals.append(f"{robot}: {exc}")
        if refusals and not any(r.endswith("no answer") for r in refusals):
            raise NoProvider(f"no robot available for {m.qualname} ({'; '.join(refusals)})")
        raise plan.error()

    def call_each(self, interface: str, method: str, args: Mapping,
                  deadline: float | None = None) -> dict[str, dict | MrtmError]:
        """Ask every robot the locator gives for the call at once (the local one too);
        each robot's result, or its error, as they stand at ``deadline`` (absolute on this
        MRTM's clock; default now plus the method's deadline). A robot that has not
        answered by then is left out: it is never waited for past the deadline."""
        m = resolve_method(interface, method)
        codec.check_args(m, args)
        deadline = of_call(self.clock.now(), self.config.deadline(m), deadline)
        plan = self._plan(interface, method, args, deadline)
        if self._each_pool is None:
            self._each_pool = ThreadPoolExecutor(max_workers=16,
                                                 thread_name_prefix=f"each-{self.me}")
        answers: dict[str, dict | MrtmError] = {}
        lock, all_in = threading.Lock(), threading.Event()

        def ask(robot: str) -> None:
            try:
                got: dict | MrtmError = self._ask_one(m, robot, args, deadline)
            except MrtmError as exc:
                got = exc
            except Exception as exc:   # a fault here must not lose the other answers
                log.exception("%s: asking %s for %s", self.me, robot, m.qualname)
                got = ProviderFailed(f"{robot}: {type(exc).__name__}")
            with lock:
                answers[robot] = got
                if len(answers) == len(plan.candidates):
                    all_in.set()
        for robot in plan.candidates:
            self._each_pool.submit(ask, robot)
        self.clock.wait(all_in, max(0.0, deadline - self.clock.now()))
        with lock:
            return dict(answers)

    def _ask_one(self, m: catalogue.Method, robot: str, args: Mapping, deadline: float,
                 ack_by: float | None = None, to_the_end: bool = True) -> dict:
        """``robot``'s result of the call (this MRTM's own, run here). An ack is awaited
        until ``ack_by`` (absolute; default the next hop's deadline) at most; the request
        is resent until the deadline (``to_the_end``) or only within that wait."""
        if robot == self.me:
            return self._run_local(m, args, next_hop(deadline))
        req = Request(self._ids(), self.me, robot, m.interface, m.name, dict(args),
                      next_hop(deadline))
        now = self.clock.now()
        ack_timeout = min(self.config.ack_timeout_s,
                          max((req.deadline if ack_by is None else ack_by) - now, 0.01))
        window = req.deadline - now if to_the_end else ack_timeout
        return dict(self.rpc.call(req, ack_timeout, window).unwrap())

    def _best_quote(self, m: catalogue.Method, args: Mapping, deadline: float | None) -> dict:
        """A quote of every free guide (``call_each``); the best by the config's rule
        (mrtm.core.bids). A quote out of range is dropped and counted."""
        answers = self.call_each(m.interface, m.name, args, deadline)
        start, end = float(args["start"]), float(args["end"])
        quotes, passed = [], []
        for robot, got in sorted(answers.items()):
            if isinstance(got, MrtmError):
                passed.append(f"{robot}: {type(got).__name__}")
                continue
            quote = bids.check_quote(robot, got, start, end)
            if quote is None:
                self.counters.drop("bad_quote")
                passed.append(f"{robot}: quote out of range")
            else:
                quotes.append(quote)
        win = bids.best(quotes, self.config.bids, start)
        log.info("%s: %s: %d quotes (%s)%s -> %s by %s", self.me, m.qualname, len(quotes),
                 ", ".join(f"{q.guide} {q.coverage}/1000 in {q.arrival - start:.0f} s"
                           for q in quotes),
                 f"; passed over {', '.join(passed)}" if passed else "",
                 win.guide if win else "none", self.config.bids.rule)
        if win is None:
            raise NoProvider(f"no guide quoted for {m.qualname} by its deadline"
                             + (f" ({'; '.join(passed)})" if passed else ""))
        return {"guide": win.guide, "coverage": win.coverage, "arrival": win.arrival}

    def _plan(self, interface, method, args, deadline, after=None):
        """The locator's plan. A robot that has just joined has not heard everyone yet: it
        gives the answers to its start-up probe PROBE_SETTLE_S to arrive, and waits up to
        an announce period for a provider before saying NoProvider."""
        probe_settled = min(self._started + PROBE_SETTLE_S, deadline)
        if self.clock.now() < probe_settled:
            self._stop.wait(probe_settled - self.clock.now())
        settle_until = min(self._started + self.config.announce_period_s, deadline)
        while True:
            self._registry_changed.clear()
            try:
                return self.locator.plan(interface, method, self.clock.now(), args, deadline,
                                         after)
            except NoProvider:
                left = settle_until - self.clock.now()
                if left <= 0:
                    raise
                self.clock.wait(self._registry_changed, left)

    def _run_local(self, m: catalogue.Method, args: Mapping, deadline: float) -> dict:
        try:
            return dict(self.providers[m.interface](m, args, deadline) or {})
        except MrtmError:
            raise
        except Exception as exc:  # a real fault: the caller gets the reason, the bridge stays up
            log.exception("local provider of %s", m.qualname)
            raise ProviderFailed(f"{self.me}: {type(exc).__name__}: {clip(str(exc), 200)}") \
                from None

    def _serve(self, req: Request) -> Reply:
        """A team-bus request addressed to this robot."""
        m = resolve_method(req.interface, req.method)
        if m.interface not in self.providers:
            raise NoProvider(f"{self.me} does not provide {m.interface}")
        # sealed arguments reach the provider as they came: the guide that keeps a visitor
        # opens their profile, the speech that speaks a sentence opens it (an MRTM that
        # only routes visitors' data never loads the cipher's memory)
        return Reply.success(req, self.me, self._run_local(m, req.args, next_hop(req.deadline)))

    def serve_app(self, req: Request) -> Reply:
        """A request of an app on this robot's own bus (Tank's), made wherever it runs with
        the app's deadline."""
        return Reply.success(req, self.me, self.call(req.interface, req.method, req.args,
                                                     deadline=req.deadline, caller=req.caller))

    # -- introspection ----------------------------------------------------------------

    def team(self) -> list[dict]:
        """The live registry, this robot first, as plain rows."""
        now = self.clock.now()
        rows = [dict(robot=self.me, kind=self.config.kind, provides=sorted(self.providers),
                     available=self._available, lease_left=None, position=self._position,
                     mismatches=[], local=True)]
        for e in self.registry.entries(now):
            a = e.announce
            rows.append(dict(robot=a.robot_id, kind=a.kind, provides=sorted(a.provides),
                             available=a.available, lease_left=e.lease_left(now),
                             position=a.position, mismatches=list(e.mismatches), local=False))
        return rows
