"""Requests and replies independent of transport, the reply cache and pending calls.

* ``Request`` / ``Reply``: frozen values; ``deadline`` is absolute epoch seconds.
* ``resolve_method``: the catalogue method a request names, or the named error (the
  arguments are checked by the wire codec, ``mrtm.wire.codec``).
* ``IdGenerator``: ids ``"<caller>-<counter>-<random>"``, unique across restarts.
* ``ReplyCache`` (provider side): a repeated request (``request_key``: same caller, id,
  method and arguments) is answered from the cache and never executed twice, nor while its
  first execution is still in progress.
* ``PendingCalls`` (caller side): correlates replies with waiting callers by id; the
  receive thread calls ``resolve``, callers block in ``wait`` until the deadline.
"""
from __future__ import annotations

import enum
import heapq
import itertools
import logging
import secrets
import threading
import types
from dataclasses import dataclass, field
from typing import Mapping

from .. import catalogue
from .clock import Clock, WallClock
from .errors import OK, Timeout, UnknownInterface, UnknownMethod, error_from_code, status_of

__all__ = ["Request", "Reply", "IdGenerator", "Claim", "ReplyCache", "PendingCalls",
           "resolve_method", "request_key"]

log = logging.getLogger(__name__)


def _frozen(mapping: Mapping | None) -> Mapping:
    return types.MappingProxyType(dict(mapping or {}))


@dataclass(frozen=True)
class Request:
    """A call of ``interface.method`` on ``target`` by ``caller``."""
    id: str
    caller: str
    target: str
    interface: str
    method: str
    args: Mapping[str, object] = field(default_factory=dict, hash=False)
    deadline: float = float("inf")

    def __post_init__(self):
        object.__setattr__(self, "args", _frozen(self.args))

    @property
    def qualname(self) -> str:
        return f"{self.interface}.{self.method}"


@dataclass(frozen=True)
class Reply:
    """The answer to request ``id`` from ``robot``: status 0 and a result, or an error."""
    id: str
    robot: str
    status: int = OK
    error: str = ""
    result: Mapping[str, object] = field(default_factory=dict, hash=False)

    def __post_init__(self):
        object.__setattr__(self, "result", _frozen(self.result))

    @property
    def ok(self) -> bool:
        return self.status == OK

    @classmethod
    def success(cls, request: Request, robot: str, result: Mapping | None = None) -> "Reply":
        return cls(request.id, robot, OK, "", result or {})

    @classmethod
    def failure(cls, request: Request, robot: str, exc: BaseException) -> "Reply":
        """The reply for an exception: an MrtmError keeps its code, others are
        ProviderFailed."""
        code, text = status_of(exc)
        return cls(request.id, robot, code, text)

    def unwrap(self) -> Mapping[str, object]:
        """The result, or raise the error the status stands for."""
        if not self.ok:
            raise error_from_code(self.status, self.error)
        return self.result


def resolve_method(interface: str, method: str) -> catalogue.Method:
    """The catalogue method, or UnknownInterface / UnknownMethod."""
    if interface not in {i.name for i in catalogue.CATALOGUE}:
        raise UnknownInterface(f"unknown interface {interface!r}")
    try:
        return catalogue.method(interface, method)
    except KeyError:
        raise UnknownMethod(f"interface {interface} has no method {method!r}") from None


def request_key(req: Request) -> int:
    """The reply cache's key of ``req``: a copy (a resend) has the same caller, id, method
    and arguments. Another caller's request with the same id, or an id reused for another
    call, is another request (apps number their calls independently). A 64-bit hash:
    in-process only, and smaller than the strings it stands for."""
    return hash((req.caller, req.id, req.interface, req.method,
                 tuple(sorted((k, repr(v)) for k, v in req.args.items()))))


class IdGenerator:
    """Thread-safe unique call ids for one caller."""

    def __init__(self, caller: str, token: str | None = None):
        self.caller = caller
        self._token = token or secrets.token_hex(4)
        self._counter = itertools.count(1)
        self._lock = threading.Lock()

    def __call__(self) -> str:
        with self._lock:
            n = next(self._counter)
        return f"{self.caller}-{n}-{self._token}"


class Claim(enum.Enum):
    """What ``ReplyCache.claim`` tells the provider side to do with a request."""
    EXECUTE = "execute"          # first sight: execute it, then ``complete``
    IN_PROGRESS = "in_progress"  # being executed: drop this copy, the reply will follow
    CACHED = "cached"            # done: resend the reply (``claim_reply``)
    ANSWERED = "answered"        # done, its reply no longer kept: drop this copy
    EXPIRED = "expired"          # past its deadline: never execute
    REFUSED = "refused"          # cache full of live entries: do not execute (reply Busy)


#: Tombstones are grouped by deadline into buckets this long (seconds).
TOMBSTONE_BUCKET_S = 1.0
#: No tombstone outlives this (s): a request with a deadline further ahead (or none) is
#: guarded this long at most, so such requests cannot pin memory for ever.
TOMBSTONE_MAX_S = 3600.0


class _Buckets:
    """Values grouped by a time bucket, dropped a whole bucket at a time (few objects
    per entry, freed together)."""
    __slots__ = ("width", "groups", "order", "count")

    def __init__(self, width: float):
        self.width = width
        self.groups: dict[int, dict | set] = {}
        self.order: list[int] = []          # heap of the bucket numbers
        self.count = 0

    def group(self, t: float, factory):
        b = int(t // self.width)
        g = self.groups.get(b)
        if g is None:
            g = self.groups[b] = factory()
            heapq.heappush(self.order, b)
        return g

    def drop_until(self, t: float) -> None:
        """Drop the buckets that end at or before ``t``."""
        while self.order and (self.order[0] + 1) * self.width <= t:
            self.count -= len(self.groups.pop(heapq.heappop(self.order)))

    def drop_oldest(self) -> bool:
        if not self.order:
            return False
        self.count -= len(self.groups.pop(heapq.heappop(self.order)))
        return True


class ReplyCache:
    """Bounded, thread-safe record of executed requests, with their recent replies.

    Requests are named by a hashable key (the bridge's is ``request_key``: caller, id,
    method and arguments, so that two callers' ids never meet).

    A completed reply is kept for ``ttl_s`` (to a quarter more), so that a repeat of a
    request whose reply was lost gets it again. Until the request's deadline a tombstone
    (a 64-bit key of the id, grouped by deadline) is kept as well: a copy arriving after
    its reply was dropped is ANSWERED, and never executed; after the deadline it is
    EXPIRED. A request without a deadline (``inf``) is protected for ``ttl_s`` only, and
    none for more than ``TOMBSTONE_MAX_S``. Memory is rate x ttl replies plus rate x
    deadline tombstones of about 60 bytes.

    At most ``max_size`` requests in progress or with a reply, and ``max_tombstones``
    tombstones. When full, the oldest replies are dropped (their tombstones still guard
    them); in-progress entries never are, and a new request that finds no room is
    REFUSED rather than risk executing a duplicate. The reply may be any value (the
    bridge keeps the encoded message).
    """

    def __init__(self, max_size: int, ttl_s: float, max_tombstones: int | None = None):
        if max_size < 1 or ttl_s <= 0:
            raise ValueError("reply cache needs max_size >= 1 and ttl_s > 0")
        self.max_size = max_size
        self.ttl_s = ttl_s
        self.max_tombstones = 64 * max_size if max_tombstones is None else max_tombstones
        self._running: dict[str, float] = {}            # id -> deadline
        self._replies = _Buckets(ttl_s / 4)              # completion time -> {id: reply}
        self._tombs = _Buckets(TOMBSTONE_BUCKET_S)       # deadline -> {hash(id)}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        """Requests in progress or holding a reply (tombstones not counted)."""
        with self._lock:
            return len(self._running) + self._replies.count

    @property
    def tombstones(self) -> int:
        with self._lock:
            return self._tombs.count

    def _reply(self, request_id: str):
        """The kept reply (never None: ``complete`` keeps no None), or None."""
        for group in self._replies.groups.values():
            reply = group.get(request_id)
            if reply is not None:
                return reply
        return None

    def claim(self, request_id: str, now: float, deadline: float = float("inf")) -> Claim:
        """Register a request id; tells whether to execute it."""
        return self.claim_reply(request_id, now, deadline)[0]

    def claim_reply(self, request_id: str, now: float,
                    deadline: float = float("inf")) -> tuple[Claim, object]:
        """``claim``, with the cached reply when the claim is CACHED (read under the same
        lock: a sweep on another thread cannot drop it in between)."""
        with self._lock:
            self._purge(now)
            if request_id in self._running:
                return Claim.IN_PROGRESS, None
            reply = self._reply(request_id)
            if reply is not None:
                return Claim.CACHED, reply
            if now >= deadline:
                return Claim.EXPIRED, None
            key = hash(request_id)
            if any(key in keys for keys in self._tombs.groups.values()):
                return Claim.ANSWERED, None
            while len(self._running) + self._replies.count >= self.max_size:
                if not self._replies.drop_oldest():
                    break
            if (len(self._running) >= self.max_size
                    or self._tombs.count >= self.max_tombstones):
                log.warning("reply cache full: refusing request %s", request_id)
                return Claim.REFUSED, None
            self._running[request_id] = deadline
            return Claim.EXECUTE, None

    def sweep(self, now: float) -> None:
        """Drop what has outlived its time (``claim`` does this too; call it when idle)."""
        with self._lock:
            self._purge(now)

    def complete(self, request_id: str, reply, now: float) -> None:
        """Store the reply of an executed request (None: executed, no reply to keep)."""
        with self._lock:
            deadline = self._running.pop(request_id, now)
            if reply is not None:
                group = self._replies.group(now, dict)
                if request_id not in group:
                    self._replies.count += 1
                group[request_id] = reply
            # the tombstone guards the id whenever its reply is gone, evicted early included
            guard = min(deadline if deadline < float("inf") else now + self.ttl_s,
                        now + TOMBSTONE_MAX_S)
            if guard > now:
                self._tombs.group(guard, set).add(hash(request_id))
                self._tombs.count += 1

    def _purge(self, now: float) -> None:
        self._replies.drop_until(now - self.ttl_s)
        # a bucket's deadlines have all passed once its end has: later copies are EXPIRED
        self._tombs.drop_until(now)


class _Pending:
    __slots__ = ("deadline", "robot", "event", "reply")

    def __init__(self, deadline: float, robot: str | None):
        self.deadline = deadline
        self.robot = robot
        self.event = threading.Event()
        self.reply: Reply | None = None


class PendingCalls:
    """Calls awaiting their reply, by request id. Thread-safe."""

    def __init__(self, clock: Clock | None = None):
        self.clock = clock or WallClock()
        self._calls: dict[str, _Pending] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        with self._lock:
            return len(self._calls)

    def add(self, request_id: str, deadline: float, robot: str | None = None) -> None:
        """Expect a reply to ``request_id`` by ``deadline``, from ``robot`` if given."""
        with self._lock:
            if request_id in self._calls:
                raise ValueError(f"call {request_id} is already pending")
            self._calls[request_id] = _Pending(deadline, robot)

    def resolve(self, reply: Reply) -> bool:
        """Hand a received reply to its waiter; False when nobody waits for it (late,
        duplicate, unknown, or from another robot than expected)."""
        with self._lock:
            p = self._calls.get(reply.id)
            if p is None or p.reply is not None or (p.robot and p.robot != reply.robot):
                return False
            p.reply = reply
        p.event.set()
        return True

    def wait(self, request_id: str) -> Reply:
        """Block until the reply arrives or the deadline passes (``Timeout``). The call is
        no longer pending afterwards, either way."""
        with self._lock:
            p = self._calls.get(request_id)
        if p is None:
            raise KeyError(f"no pending call {request_id}")
        try:
            while not p.event.is_set():
                left = p.deadline - self.clock.now()
                if left <= 0:
                    break
                self.clock.wait(p.event, left)
        finally:
            with self._lock:
                self._calls.pop(request_id, None)
        if p.reply is None:
            raise Timeout(f"no reply to {request_id} before the deadline"
                          + (f" from {p.robot}" if p.robot else ""))
        return p.reply

    def cancel(self, request_id: str) -> None:
        """Stop waiting for a call (a waiter gets Timeout); a later reply is ignored."""
        with self._lock:
            p = self._calls.pop(request_id, None)
        if p is not None:
            p.event.set()
