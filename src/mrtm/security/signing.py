"""Signed team-bus messages: an envelope around every payload, with replay, staleness and
size checks on receive. Version 2 is tagged with HMAC-SHA256 and the team key; version 3
with the sending robot's own Ed25519 key, checked against the team roster
(``mrtm.security.identity``): the same layout, a 64-byte signature for the 32-byte MAC.

Envelope, version 2 (integers big-endian): a trailer after the payload, so that the
payload, an LCM struct, still starts the message and lcm-spy and lcm-logger decode it
(LCM decoders read their fields and ignore what follows)::

    offset       size  field
    0            N     payload (the inner message, e.g. an LCM struct)
    N            L     sender id, UTF-8
    N+L          8     boot id: random, drawn once per SignedTransport
    N+L+8        8     sequence, u64, 1, 2, 3 ... per boot
    N+L+16       8     timestamp, i64 microseconds since the epoch (sender's wall clock)
    N+L+24       1     L: sender id length, 1..64
    N+L+25       1     version (2)
    N+L+26       3     magic b"MRS"
    N+L+29       32    HMAC-SHA256(key, u16 len(channel) | channel | bytes [0, N+L+29))

A receiver reads the envelope from its end.
The channel is inside the MAC, so a message cannot be moved to another channel.

Replay protection. A receiver keeps, per ``(sender, boot id)``, the highest sequence
seen and a bitmap of the REPLAY_WINDOW sequences below it: a higher sequence is taken, a
lower one inside the window is taken once (reordering), anything else is "replayed".
A message is also refused unless its timestamp is within ``window_s`` of the local clock
("stale" / "future"). A restarted sender draws a new boot id, so its sequence may start
again at 1 and is taken at once. The state of a boot is forgotten once every message it
took is older than ``now - window_s`` (its newest timestamp plus ``window_s`` has passed,
plus a margin): from then on the timestamp check alone refuses those messages, so old
boots cannot be replayed and the table stays small. This assumes the wall clock is
slewed, not stepped back by more than the margin (NTP).

The team key is shared: a valid MAC proves the message came from a key holder, not from
the robot it names; a version 3 signature proves the robot it names. Messages this process publishes come back by multicast (LCM
delivers them, MemoryBus too) and are verified and delivered like any other, once.

Each ``subscribe`` keeps its own replay state, so two overlapping subscriptions each get
a message once; a bad message is counted once per subscription it matched.
"""
from __future__ import annotations

import hashlib
import hmac
import logging
import os
import struct
import threading
import time
from dataclasses import dataclass
from typing import Callable

from mrtm.core import trace
from mrtm.core.droplog import DropLog
from mrtm.core.errors import MrtmError, clip
from mrtm.teambus import channels
from mrtm.teambus.transport import BusCounters, Transport, deliver

__all__ = ["SignedTransport", "EnvelopeCodec", "Envelope", "EnvelopeError", "ReplayGuard",
           "MAGIC", "VERSION", "MAX_PAYLOAD", "MAX_SENDER", "MAX_ENVELOPE", "MIN_KEY_BYTES",
           "REPLAY_WINDOW", "DEFAULT_WINDOW_S", "REASONS"]

log = logging.getLogger(__name__)

MAGIC = b"MRS"
VERSION = 2
#: Largest payload a signed message may carry (bytes).
MAX_PAYLOAD = 64 * 1024
MAX_SENDER = 64
MAC_LEN = 32
MIN_KEY_BYTES = 32
#: Sequences below the highest one seen that may still arrive (once each).
REPLAY_WINDOW = 64
DEFAULT_WINDOW_S = 10.0
#: Extra time a boot's replay state is kept beyond what the timestamp window needs.
EXPIRY_MARGIN_S = 2.0
#: Most (sender, boot) states kept; a new one beyond that is refused ("too_many_senders").
MAX_PEERS = 1024
#: Most boots of one sender kept: a new one beyond them takes the place of that sender's
#: quietest, so one member cycling boot ids fills its own share only.
BOOTS_PER_SENDER = 4

_TAIL = struct.Struct(">8sQqBB3s")     # boot id, sequence, timestamp, L, version, magic
_CHANNEL_LEN = struct.Struct(">H")
SIG_LEN = 64                           # an Ed25519 signature (version 3)
#: The largest envelope of either version.
MAX_ENVELOPE = MAX_PAYLOAD + MAX_SENDER + _TAIL.size + max(MAC_LEN, SIG_LEN)

#: Every reason a receiver drops a message for, with what it means.
REASONS = {
    "unsigned": "no envelope magic at the end: a plain (unsigned) message or noise",
    "bad_version": "an envelope of a version this code does not read",
    "truncated": "shorter than its header or its length fields say",
    "garbage": "envelope trailer invalid (sender length, sender text)",
    "oversized": "longer than MAX_ENVELOPE, or a payload length above MAX_PAYLOAD",
    "bad_signature": "MAC or signature mismatch: wrong key, other channel, altered bytes",
    "not_addressed": "a call's pairwise tag (version 4) that only the robot it is addressed "
                     "to can check",
    "unknown_sender": "signed as a robot the team roster does not list (or has revoked)",
    "sender_mismatch": "the message speaks for another robot than the one that signed it",
    "not_granted": "offers or answers for an interface the roster does not grant its robot",
    "stale": "timestamp older than the window",
    "future": "timestamp newer than the window",
    "replayed": "sequence already seen, or below the replay window",
    "too_many_senders": "replay table full (MAX_PEERS live boots)",
    "internal_error": "a bug in verification (logged); never expected",
}


class EnvelopeError(MrtmError, ValueError):
    """A message that fails verification; ``reason`` is a key of REASONS."""

    def __init__(self, reason: str, text: str = ""):
        super().__init__(text or reason)
        self.reason = reason


@dataclass(frozen=True)
class Envelope:
    """A verified envelope's header fields and its payload."""
    sender: str
    boot: bytes
    seq: int
    utime: int
    payload: bytes


class HmacScheme:
    """Version 2: an HMAC-SHA256 tag with the team key (any key holder may sign as anyone).
    The MAC state is keyed once, then copied.

    A tag scheme gives ``tag_lens`` (version -> tag length), ``version_for(sender, to)``
    (the version of a message to ``to``, the robot a call channel is addressed to, or
    None), ``tag(sender, message, version, to)`` and ``check(sender, message, tag,
    version, to)`` (EnvelopeError when it does not hold)."""
    version = 2
    tag_len = MAC_LEN
    tag_lens = {2: MAC_LEN}

    def __init__(self, key: bytes):
        if not isinstance(key, (bytes, bytearray)) or len(key) < MIN_KEY_BYTES:
            raise ValueError(f"team key must be at least {MIN_KEY_BYTES} bytes")
        self._mac = hmac.new(bytes(key), digestmod=hashlib.sha256)

    def version_for(self, sender: str, to: str | None) -> int:
        return 2

    def tag(self, sender: str, message: bytes, version: int = 2, to: str | None = None
            ) -> bytes:
        mac = self._mac.copy()
        mac.update(message)
        return mac.digest()

    def check(self, sender: str, message: bytes, tag: bytes, version: int = 2,
              to: str | None = None) -> None:
        if not hmac.compare_digest(self.tag(sender, message), tag):
            raise EnvelopeError("bad_signature", "MAC mismatch")


class EnvelopeCodec:
    """Seal and open envelopes with a tag scheme: ``HmacScheme`` (the team key; a key given
    as bytes means this) or ``mrtm.security.identity.RobotScheme`` (each robot its own
    Ed25519 key, under the team roster). The tag covers the channel and everything before
    it."""

    def __init__(self, scheme):
        self.scheme = HmacScheme(scheme) if isinstance(scheme, (bytes, bytearray)) else scheme
        self._tags = sorted(self.scheme.tag_lens.items())   # (version, tag length)
        self.max_envelope = MAX_PAYLOAD + MAX_SENDER + _TAIL.size + max(
            n for _, n in self._tags)

    @staticmethod
    def _message(channel: bytes, signed: bytes) -> bytes:
        return b"".join((_CHANNEL_LEN.pack(len(channel)), channel, signed))

    def seal(self, channel: str, sender: str, boot: bytes, seq: int, utime: int,
             payload: bytes) -> bytes:
        """The envelope bytes; ValueError when a field is out of range."""
        name = sender.encode("utf-8")
        if not 1 <= len(name) <= MAX_SENDER:
            raise ValueError(f"sender id must be 1..{MAX_SENDER} bytes of UTF-8: {sender!r}")
        if len(payload) > MAX_PAYLOAD:
            raise EnvelopeError("oversized", f"payload of {len(payload)} bytes on {channel} "
                                f"is over MAX_PAYLOAD ({MAX_PAYLOAD})")
        if len(boot) != 8:
            raise ValueError("boot id must be 8 bytes")
        to = channels.addressee(channel)
        version = self.scheme.version_for(sender, to)
        signed = b"".join((payload, name, _TAIL.pack(boot, seq, utime, len(name), version,
                                                     MAGIC)))
        return signed + self.scheme.tag(sender, self._message(_channel_bytes(channel), signed),
                                        version, to)

    def _layout(self, data: bytes) -> tuple[int, int]:
        """``(version, tag length)`` of the envelope: the first of the scheme's whose
        magic and version byte stand where that tag length puts them."""
        n, found = len(data), None
        for version, tag_len in self._tags:
            if n >= tag_len + 3 and bytes(data[n - tag_len - 3:n - tag_len]) == MAGIC:
                if n >= tag_len + 4 and data[n - tag_len - 4] == version:
                    return version, tag_len
                found = found or (data[n - tag_len - 4] if n >= tag_len + 4 else None,
                                  tag_len)
        if found is None:
            raise EnvelopeError("unsigned", "no envelope magic at the end")
        if n < _TAIL.size + found[1] + 1:
            raise EnvelopeError("truncated", f"{n}-byte envelope")
        raise EnvelopeError("bad_version", f"envelope version {found[0]}")

    def open(self, channel: str, data: bytes, check: bool = True) -> Envelope:
        """Check layout and tag (not freshness nor replay); EnvelopeError otherwise.
        ``check=False`` reads the envelope without its tag (a recorded bus, where a pairwise
        tag cannot be checked by a third party)."""
        n = len(data)
        if n > self.max_envelope:
            raise EnvelopeError("oversized", f"{n} bytes, over the largest envelope")
        version, tag_len = self._layout(data)
        fixed = _TAIL.size + tag_len
        if n < fixed + 1:
            raise EnvelopeError("truncated", f"{n}-byte envelope")
        boot, seq, utime, slen, version, _ = _TAIL.unpack_from(data, n - fixed)
        if not 1 <= slen <= MAX_SENDER:
            raise EnvelopeError("garbage", f"sender id length {slen}")
        start = n - fixed - slen
        if start < 0:
            raise EnvelopeError("truncated", f"{n} bytes, the trailer needs {fixed + slen}")
        if start > MAX_PAYLOAD:
            raise EnvelopeError("oversized", f"payload of {start} bytes")
        try:
            chan = _channel_bytes(channel)
        except ValueError:
            raise EnvelopeError("garbage", "channel name not encodable") from None
        try:
            sender = bytes(data[start:start + slen]).decode("utf-8")
        except UnicodeDecodeError:
            raise EnvelopeError("garbage", "sender id is not UTF-8") from None
        if check:
            self.scheme.check(sender, self._message(chan, bytes(data[:n - tag_len])),
                              bytes(data[n - tag_len:]), version, channels.addressee(channel))
        return Envelope(sender, bytes(boot), seq, utime, bytes(data[:start]))


def _channel_bytes(channel: str) -> bytes:
    raw = channel.encode("utf-8")
    if len(raw) > 0xFFFF:
        raise ValueError("channel name over 65535 bytes")
    return raw


class _Peer:
    __slots__ = ("top", "bits", "newest")

    def __init__(self, seq: int, utime: int):
        self.top, self.bits, self.newest = seq, 1, utime


class ReplayGuard:
    """Freshness and replay state of one receiver, keyed by ``(sender, boot id)``."""

    def __init__(self, window_s: float = DEFAULT_WINDOW_S,
                 clock: Callable[[], float] = time.time, max_peers: int = MAX_PEERS):
        if not window_s > 0:
            raise ValueError("window_s must be positive")
        self.window_us = int(window_s * 1e6)
        self.clock = clock
        self.max_peers = max_peers
        self._peers: dict[tuple[str, bytes], _Peer] = {}
        self._lock = threading.Lock()
        self._next_sweep = float("-inf")

    def __len__(self) -> int:
        return len(self._peers)

    def check(self, env: Envelope) -> None:
        """Take ``env`` (recording its sequence) or raise EnvelopeError."""
        now = self.clock()
        now_us = int(now * 1e6)
        if env.utime < now_us - self.window_us:
            raise EnvelopeError("stale", f"{env.sender}: {(now_us - env.utime) / 1e6:.3f} s old")
        if env.utime > now_us + self.window_us:
            raise EnvelopeError("future", f"{env.sender}: {(env.utime - now_us) / 1e6:.3f} s ahead")
        key = (env.sender, env.boot)
        with self._lock:
            if now >= self._next_sweep or len(self._peers) >= self.max_peers:
                self._sweep(now_us)
                self._next_sweep = now + 1.0
            peer = self._peers.get(key)
            if peer is None:
                mine = [k for k in self._peers if k[0] == env.sender]
                if len(mine) >= BOOTS_PER_SENDER:
                    del self._peers[min(mine, key=lambda k: self._peers[k].newest)]
                elif len(self._peers) >= self.max_peers:
                    raise EnvelopeError("too_many_senders", f"{len(self._peers)} live boots")
                self._peers[key] = _Peer(env.seq, env.utime)
                return
            if env.seq > peer.top:
                shift = env.seq - peer.top
                peer.bits = ((peer.bits << shift) | 1) if shift < REPLAY_WINDOW else 1
                peer.bits &= (1 << REPLAY_WINDOW) - 1
                peer.top = env.seq
            else:
                back = peer.top - env.seq
                if back >= REPLAY_WINDOW or peer.bits >> back & 1:
                    raise EnvelopeError("replayed", f"{env.sender}: sequence {env.seq}")
                peer.bits |= 1 << back
            peer.newest = max(peer.newest, env.utime)

    def _sweep(self, now_us: int) -> None:
        horizon = now_us - self.window_us - int(EXPIRY_MARGIN_S * 1e6)
        for key in [k for k, p in self._peers.items() if p.newest < horizon]:
            del self._peers[key]


Handler = Callable[[str, bytes], None]


class SignedTransport:
    """A ``Transport`` that signs what it publishes and verifies what it receives.

    ``clock`` is the wall clock in seconds (``time.time``; not simulated time).
    Drops are counted in ``counters`` (the inner transport's when it has them).
    """

    def __init__(self, inner: Transport, key, sender: str,
                 clock: Callable[[], float] = time.time,
                 window_s: float = DEFAULT_WINDOW_S, counters: BusCounters | None = None,
                 admit: Callable[[str, str, bytes], str | None] | None = None):
        """``key``: the team key (bytes: HMAC, version 2) or a tag scheme (``RobotScheme``:
        this robot's own signature, version 3; its identity's name is then the sender).
        ``admit(channel, sender, payload)``: a reason to drop a verified message (it speaks
        for another robot, offers what its robot may not), or None."""
        sender = getattr(getattr(key, "identity", None), "name", None) or sender
        name = sender.encode("utf-8")
        if not 1 <= len(name) <= MAX_SENDER:
            raise ValueError(f"sender id must be 1..{MAX_SENDER} bytes of UTF-8: {sender!r}")
        self.inner = inner
        self.sender = sender
        self.clock = clock
        self.window_s = window_s
        self.counters = counters or getattr(inner, "counters", None) or BusCounters()
        self.boot_id = os.urandom(8)
        self._codec = EnvelopeCodec(key)
        self._admit = admit
        self._drops = DropLog(log, "team-bus messages dropped")
        self.url = getattr(inner, "url", "")
        self._seq = 0
        self._lock = threading.Lock()
        self._where = f"{sender}@team-bus"
        ReplayGuard(window_s, clock)        # validate window_s now, not at subscribe

    def publish(self, channel: str, data: bytes) -> None:
        """Sign and publish; EnvelopeError ("oversized") for a payload over MAX_PAYLOAD."""
        trace.mark(self._where, "sign")
        with self._lock:
            self._seq += 1
            seq = self._seq
            utime = int(self.clock() * 1e6)
        sealed = self._codec.seal(channel, self.sender, self.boot_id, seq, utime, bytes(data))
        trace.mark(self._where, "publish")
        self.inner.publish(channel, sealed)
        trace.mark(self._where, "published")

    def subscribe(self, pattern: str, handler: Handler) -> None:
        """Deliver verified payloads of channels matching ``pattern`` to ``handler``."""
        guard = ReplayGuard(self.window_s, self.clock)

        def on_message(channel: str, data: bytes) -> None:
            self.receive(channel, data, handler, guard)
        self.inner.subscribe(pattern, on_message)

    def receive(self, channel: str, data: bytes, handler: Handler, guard: ReplayGuard) -> bool:
        """Verify one message; hand its payload to ``handler`` (True) or count a drop
        (False). Never raises."""
        trace.mark(self._where, "verify")
        try:
            env = self._codec.open(channel, data)
            guard.check(env)
            refusal = self._admit(channel, env.sender, env.payload) if self._admit else None
            if refusal is not None:
                raise EnvelopeError(refusal, f"{env.sender} on {channel[:80]}")
        except EnvelopeError as exc:
            self.counters.drop(exc.reason)
            self._drops.note(exc.reason, "%s dropped a message on %s: %s (%s)", self.sender,
                             clip(channel), exc.reason, clip(str(exc), 200))
            return False
        except Exception:   # a verification bug must not stop the receive loop
            self.counters.drop("internal_error")
            log.exception("verifying a message on %s", channel)
            return False
        trace.mark(self._where, "verified")
        deliver(handler, channel, env.payload)
        return True

    def close(self) -> None:
        self.inner.close()
