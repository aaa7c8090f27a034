"""Request/reply over a ``Transport``: at most once, acked, never hanging.

A caller publishes the request and waits for an ack ("accepted, executing") for at most
``ack_timeout``, resending the request meanwhile; no ack means the request was certainly
not executed (``NotAccepted``), so another provider may be tried. After the ack it waits
for the reply until the call's deadline (``Timeout``), repeating the request every ack
timeout so that a lost reply is sent again. The serving side executes each
request id once (``ReplyCache``): a repeated id is answered from the cache (for
``REPLY_TTL_S``; later copies are dropped until the deadline) or, while it runs, re-acked.
A reply is an ack too, so the first ack of a request is sent only if it is still running
``ACK_DELAY_S`` after it arrived: a quick call costs a request and a reply, no more.
"""
from __future__ import annotations

import collections
import logging
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

from mrtm import catalogue
from mrtm.core import trace
from mrtm.core.ids import ID
from mrtm.teambus import channels
from mrtm.teambus.transport import BusCounters
from mrtm.core.calls import (Claim, PendingCalls, Reply, ReplyCache, Request, request_key,
                             resolve_method)
from mrtm.core.clock import Clock, WallClock
from mrtm.core.droplog import DropLog
from mrtm.core.errors import (BadArguments, Busy, CatalogueMismatch, ProviderFailed, Timeout,
                              UnknownInterface, UnknownMethod, clip)
from mrtm.wire import codec

__all__ = ["RpcEndpoint", "NotAccepted"]

REPLY_TTL_S = 1.0
#: A request still running this long after it arrived is acked (well under a caller's
#: first resend, ack_timeout / (resends + 1): 0.1 s with the defaults).
ACK_DELAY_S = 0.02
#: The error a request that cannot be decoded is answered with, by DecodeError reason.
_REFUSALS = {"bad_arguments": BadArguments, "malformed": BadArguments,
             "unknown_type": CatalogueMismatch}

log = logging.getLogger(__name__)


class NotAccepted(Timeout):
    """No ack before the ack timeout: the provider did not execute the call."""


class _DelayedAcks:
    """Acks the requests still running ``delay`` seconds after they arrived, from one
    thread that wakes at most every ``delay / 2``."""

    def __init__(self, send, delay: float):
        self._send = send
        self.delay = delay
        self._due: collections.deque = collections.deque()   # (due, request, done), FIFO
        self._cv = threading.Condition()
        self._closed = False
        self._thread = threading.Thread(target=self._run, daemon=True, name="rpc-acks")
        self._thread.start()

    def arm(self, req: Request) -> threading.Event:
        """Ack ``req`` later unless the returned event is set first (by its reply)."""
        done = threading.Event()
        with self._cv:
            self._due.append((time.monotonic() + self.delay, req, done))
            if len(self._due) == 1:
                self._cv.notify()
        return done

    def _run(self) -> None:
        while True:
            with self._cv:
                while not self._due and not self._closed:
                    self._cv.wait()
                if self._closed:
                    return
                wait = self._due[0][0] - time.monotonic()
                if wait > 0:
                    self._cv.wait(max(wait, self.delay / 2))
                horizon = time.monotonic() + self.delay / 2
                ready = []
                while self._due and self._due[0][0] <= horizon:
                    ready.append(self._due.popleft())
            for _, req, done in ready:
                if not done.is_set():
                    try:
                        self._send(req)
                    except Exception:   # a failed ack is a lost ack: the caller resends
                        log.exception("ack of %s", req.id)

    def close(self) -> None:
        with self._cv:
            self._closed = True
            self._cv.notify()


class RpcEndpoint:
    """The request/reply protocol for robot ``me`` on ``transport`` (``sealer``: the team
    bus's, which seals a call's ``sealed`` arguments)."""

    def __init__(self, transport, me: str, prefix: str = channels.TEAM_PREFIX,
                 clock: Clock | None = None, workers: int = 8,
                 counters: BusCounters | None = None, resends: int = 4,
                 ack_delay: float = ACK_DELAY_S, sealer=None):
        self.transport = transport
        self.sealer = sealer
        self.me = me
        self.prefix = prefix
        self.clock = clock or WallClock()
        self.counters = counters or getattr(transport, "counters", None) or BusCounters()
        self.resends = resends
        self.pending = PendingCalls(self.clock)
        # A reply is kept REPLY_TTL_S, then a tombstone until its request's deadline (a
        # later copy is dropped, never run): memory is rate x TTL replies.
        self.cache = ReplyCache(max_size=4096, ttl_s=REPLY_TTL_S)
        self._acks: dict[str, threading.Event] = {}
        self._replied: dict[str, threading.Event] = {}
        self._lock = threading.Lock()
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix=f"rpc-{me}")
        self._fingerprints = codec.wire_fingerprints()
        self._handler: Callable[[Request], Reply] | None = None
        self._ack_delay = ack_delay
        self._delayed: _DelayedAcks | None = None
        self._drops = DropLog(log, "requests dropped or refused")
        self._where = f"{me}@{'team-bus' if prefix == channels.TEAM_PREFIX else prefix}"
        transport.subscribe(channels.replies_to(prefix, me), self._on_reply)
        transport.subscribe(channels.acks_to(prefix, me), self._on_ack)

    # -- caller side ------------------------------------------------------------------

    def call(self, req: Request, ack_timeout: float, ack_window: float | None = None) -> Reply:
        """Send ``req`` and return its reply; NotAccepted or Timeout otherwise.

        The request is resent every ``ack_timeout / (resends + 1)`` until acked, for
        ``ack_window`` seconds (default ``ack_timeout``; a caller with no other provider to
        turn to gives it the time left to the deadline)."""
        trace.mark(self._where, "call")
        data = codec.encode_request(req, self._fingerprints[req.qualname], self.sealer)
        channel = channels.request(self.prefix, req.target, req.interface, req.method)
        accepted, replied = threading.Event(), threading.Event()
        with self._lock:
            self._acks[req.id] = accepted
            self._replied[req.id] = replied
        self.pending.add(req.id, req.deadline, robot=req.target)
        try:
            window = ack_timeout if ack_window is None else max(ack_timeout, ack_window)
            ack_by = min(self.clock.now() + window, req.deadline)
            step = ack_timeout / (self.resends + 1)
            while True:
                self.transport.publish(channel, data)
                trace.mark(self._where, "sent")
                left = ack_by - self.clock.now()
                if left <= 0 or self.clock.wait(accepted, min(step, left)):
                    break
            if not accepted.is_set():
                self.pending.cancel(req.id)
                raise NotAccepted(f"{req.target} did not accept {req.qualname} within "
                                  f"{window:g} s")
            # Accepted: a lost reply is recovered by repeating the request every ack
            # timeout; the provider answers a repeat from its cache, or re-acks it while
            # it runs, and never executes it twice.
            # (backing off from the ack step to the ack timeout, so that a long call is
            # not flooded with repeats)
            while not self.clock.wait(replied, max(0.0, min(
                    step, req.deadline - self.clock.now()))):
                if self.clock.now() >= req.deadline:
                    break
                self.transport.publish(channel, data)
                step = min(2 * step, ack_timeout)
            reply = self.pending.wait(req.id)
            trace.mark(self._where, "done")
            return reply
        finally:
            with self._lock:
                self._acks.pop(req.id, None)
                self._replied.pop(req.id, None)

    def _on_ack(self, channel: str, data: bytes) -> None:
        ack = self._decode(data, "ack", channel)
        if ack is None:
            return
        if not ack.accepted:     # refused before reaching a method: the final answer
            self._resolve(Reply(ack.id, ack.robot, ack.status, ack.error))
            return
        with self._lock:
            event = self._acks.get(ack.id)
        if event is None:
            self.counters.drop("unexpected_ack")
            return
        event.set()

    def _on_reply(self, channel: str, data: bytes) -> None:
        trace.mark(self._where, "reply in")
        reply = self._decode(data, "reply", channel)
        if reply is not None:
            self._resolve(reply)

    def _resolve(self, reply: Reply) -> None:
        with self._lock:
            event = self._acks.get(reply.id)
            replied = self._replied.get(reply.id)
        if not self.pending.resolve(reply):
            self.counters.drop("unexpected_reply")
            return
        if event is not None:   # a reply is an ack too (it may overtake the ack)
            event.set()
        if replied is not None:
            replied.set()

    # -- serving side -----------------------------------------------------------------

    def serve(self, handler: Callable[[Request], Reply]) -> None:
        """Execute requests addressed to ``me`` with ``handler`` (on a worker thread)."""
        self._handler = handler
        if self._ack_delay > 0 and self._delayed is None:
            self._delayed = _DelayedAcks(self._publish_ack, self._ack_delay)
        self.transport.subscribe(channels.requests_to(self.prefix, self.me), self._on_request)

    def _on_request(self, channel: str, data: bytes) -> None:
        trace.mark(self._where, "request in")
        try:
            kind, value = codec.decode(data, channel)
        except codec.DecodeError as exc:
            header = exc.header or codec.peek_header(data)
            error = _REFUSALS.get(exc.reason)
            self._refuse(channel, header, exc.reason, error and error(
                f"{self.me} cannot read this request ({exc.reason}): {clip(str(exc), 200)}"))
            return
        if kind != "request":
            self._refuse(channel, None, "wrong_channel", None)
            return
        req, fingerprint = value
        if not ID.fullmatch(req.caller):
            self._refuse(channel, None, "bad_caller", None)
            return
        if req.target != self.me or channels.request_method(
                self.prefix, self.me, channel) != (req.interface, req.method):
            self._refuse(channel, req, "misaddressed", BadArguments(
                f"a {req.qualname} request for {clip(req.target)} on channel {clip(channel)}"))
            return
        if fingerprint != self._fingerprints.get(req.qualname):
            self._refuse(channel, req, "catalogue_mismatch", CatalogueMismatch(
                f"{self.me} was built from a different catalogue for {req.qualname}"))
            return
        unsealed = codec.unsealed_args(catalogue.method(req.interface, req.method), req.args) \
            if self.sealer is not None else ()
        if unsealed:          # a keyed team bus carries a visitor's data sealed, or not at all
            self._refuse(channel, req, "unsealed", BadArguments(
                f"{req.qualname}: argument {unsealed[0]!r} arrived unsealed on a keyed team "
                "bus"))
            return
        now = self.clock.now()
        key = request_key(req)
        claim, cached = self.cache.claim_reply(key, now, req.deadline)
        if claim is Claim.EXPIRED:
            self.counters.drop("expired")
            self._drops.note("expired", "%s dropped a request of %s on %s: past its deadline",
                             self.me, clip(req.caller), clip(channel))
        elif claim is Claim.ANSWERED:
            # executed, its reply no longer kept: an ack tells the caller it ran, so it
            # waits for its deadline (Timeout) and never tries another provider
            self.counters.drop("answered")
            self._publish_ack(req)
        elif claim is Claim.IN_PROGRESS:
            self._publish_ack(req)
        elif claim is Claim.CACHED:
            self._send_reply(req, cached)
        elif claim is Claim.REFUSED:      # cache full of live calls: refuse, never run blind
            self._send_error(req.caller, req.interface, req.method, req.id,
                             Busy(f"{self.me} is serving too many calls"))
        elif self._delayed is not None:
            trace.mark(self._where, "to worker")
            self._pool.submit(self._execute, req, key, self._delayed.arm(req))
        else:
            self._publish_ack(req)
            self._pool.submit(self._execute, req, key)

    def _refuse(self, channel: str, header, reason: str, error) -> None:
        """A request that is not executed: counted; answered with ``error`` when the
        caller can be told (it names itself and the call's id), on the method's reply
        channel, or on its ack channel when the channel names no catalogue method."""
        self.counters.drop(reason)
        caller = getattr(header, "caller", "") or ""
        rid = getattr(header, "id", "") or ""
        if error is None or not rid or len(rid) > codec.MAX_ID or \
                not ID.fullmatch(caller):
            self._drops.note(reason, "%s dropped a request on %s it cannot answer: %s",
                             self.me, clip(channel), reason)
            return
        self._drops.note(reason, "%s refused a request of %s on %s: %s", self.me, caller,
                         clip(channel), clip(str(error), 200))
        named = channels.request_method(self.prefix, self.me, channel)
        try:
            m = resolve_method(*named) if named else None
        except (UnknownInterface, UnknownMethod) as exc:
            error, m = exc, None
        if m is None:
            if named is None:
                error = UnknownMethod(f"channel {clip(channel)} names no Interface.method")
            self.transport.publish(channels.ack(self.prefix, caller),
                                   codec.encode_ack(rid, self.me, error.code, str(error)))
        else:
            self._send_error(caller, m.interface, m.name, rid, error)

    def _execute(self, req: Request, key: int, replied: threading.Event | None = None) -> None:
        trace.mark(self._where, "worker")
        try:
            reply = self._handler(req)
        except Exception as exc:  # a provider failure is a reply, never a crash
            log.debug("%s from %s failed", req.qualname, req.caller, exc_info=True)
            reply = Reply.failure(req, self.me, exc)
        trace.mark(self._where, "handled")
        try:
            data = self._encode_reply(req, reply)
        except Exception:   # not even a failure reply encodes: it ran, nothing to send
            log.exception("reply of %s %s cannot be encoded", req.qualname, req.id)
            self.cache.complete(key, None, self.clock.now())
            return
        self.cache.complete(key, data, self.clock.now())   # kept encoded: compact
        if replied is not None:
            replied.set()          # the reply is the ack
        trace.mark(self._where, "reply")
        self._send_reply(req, data)
        trace.mark(self._where, "replied")

    def _publish_ack(self, req: Request) -> None:
        self.transport.publish(channels.ack(self.prefix, req.caller),
                               codec.encode_ack(req.id, self.me))

    def _encode_reply(self, req: Request, reply: Reply) -> bytes:
        m = catalogue.method(req.interface, req.method)
        try:
            return codec.encode_reply(m, reply)
        except BadArguments as exc:   # the provider returned a value of the wrong type
            return codec.encode_reply(m, Reply.failure(req, self.me, exc))
        except Exception as exc:      # e.g. a string LCM cannot encode
            return codec.encode_reply(m, Reply.failure(req, self.me, ProviderFailed(
                f"the reply of {req.qualname} cannot be encoded ({type(exc).__name__})")))

    def _send_reply(self, req: Request, data: bytes) -> None:
        self.transport.publish(channels.reply(self.prefix, req.caller, req.interface,
                                              req.method), data)

    def _send_error(self, caller, interface, method, rid, exc) -> None:
        try:
            m = catalogue.method(interface, method)
        except KeyError:
            return
        reply = Reply(rid, self.me, exc.code, str(exc))
        self.transport.publish(channels.reply(self.prefix, caller, interface, method),
                               codec.encode_reply(m, reply))

    def _decode(self, data: bytes, want: str, channel: str):
        try:
            kind, value = codec.decode(data, channel)
        except codec.DecodeError as exc:
            self.counters.drop(exc.reason)
            return None
        if kind != want:
            self.counters.drop("wrong_channel")
            return None
        return value

    def sweep(self) -> None:
        """Forget replies and tombstones past their time, also when no request comes, and
        log the summary of recent drops, if one is due."""
        self.cache.sweep(self.clock.now())
        self._drops.flush()

    def close(self) -> None:
        if self._delayed is not None:
            self._delayed.close()
        self._pool.shutdown(wait=False, cancel_futures=True)
