"""Signed team bus: round trips over MemoryBus, every drop reason, replay and restart."""
import hashlib
import hmac
import struct
import subprocess
import sys
import threading
import time

import pytest

from mrtm.teambus import MemoryBus
from mrtm.security import signing
from mrtm.security.signing import (MAX_ENVELOPE, MAX_PAYLOAD, REPLAY_WINDOW, Envelope,
                              EnvelopeCodec, EnvelopeError, ReplayGuard, SignedTransport)
from mrtm.wire import codec
from mrtm.wire.codec import _DECODERS

KEY = b"k" * 32
OTHER_KEY = b"o" * 32
NOW = 1_700_000_000.0
CHAN = "MRTM_PROBE"


class Clock:
    def __init__(self, t=NOW):
        self.t = t

    def __call__(self):
        return self.t


class Inbox:
    """A handler that records what it gets; ``wait(n)`` for n messages."""

    def __init__(self):
        self.got = []
        self._cond = threading.Condition()

    def __call__(self, channel, data):
        with self._cond:
            self.got.append((channel, data))
            self._cond.notify_all()

    def wait(self, n, timeout=2.0):
        with self._cond:
            assert self._cond.wait_for(lambda: len(self.got) >= n, timeout), self.got
        return self.got


def wait_until(predicate, timeout=2.0):
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.002)


@pytest.fixture
def team():
    """A MemoryBus with a signed 'cobot1' (receiving on every channel), a signed 'tank'
    and a raw (unsigned) transport for the attacker; all on one manual clock."""
    bus, clock = MemoryBus(), Clock()
    rx = SignedTransport(bus.transport(), KEY, "cobot1", clock=clock, window_s=5.0)
    tx = SignedTransport(bus.transport(), KEY, "tank", clock=clock, window_s=5.0)
    raw = bus.transport()
    inbox = Inbox()
    rx.subscribe(".*", inbox)
    yield rx, tx, raw, inbox, clock
    for t in (rx, tx, raw):
        t.close()


def seal(codec_=None, seq=1, utime=None, payload=b"hello", channel=CHAN, sender="tank",
         boot=b"B" * 8):
    return (codec_ or EnvelopeCodec(KEY)).seal(channel, sender, boot, seq,
                                               int((utime or NOW) * 1e6), payload)


def test_round_trip_and_own_loopback(team):
    rx, tx, raw, inbox, _ = team
    own = Inbox()
    tx.subscribe(CHAN, own)
    payload = codec.encode_probe("tank", 5)
    tx.publish(CHAN, payload)
    assert inbox.wait(1) == [(CHAN, payload)]
    assert own.wait(1) == [(CHAN, payload)]        # our own message, looped back, once
    assert codec.decode(inbox.got[0][1])[1] == ("tank", 5)
    rx.publish("OTHER", b"x")
    assert inbox.wait(2)[1] == ("OTHER", b"x")     # the receiver's own, too
    time.sleep(0.05)
    assert len(own.got) == 1 and rx.counters.dropped == {}


def test_envelope_layout_is_as_documented():
    data = seal(seq=7, utime=NOW, payload=b"PAY", sender="tank", boot=b"12345678")
    assert data[:3] == b"PAY" and data[3:7] == b"tank"      # the payload comes first
    boot, seq, utime, slen, version, magic = struct.unpack(">8sQqBB3s", data[7:36])
    assert (boot, seq, utime) == (b"12345678", 7, int(NOW * 1e6))
    assert (slen, version, magic) == (4, 2, b"MRS") and len(data) == 36 + 32
    mac = hmac.new(KEY, struct.pack(">H", len(CHAN)) + CHAN.encode() + data[:36],
                   hashlib.sha256).digest()
    assert data[36:] == mac
    assert EnvelopeCodec(KEY).open(CHAN, data) == Envelope("tank", b"12345678", 7,
                                                           int(NOW * 1e6), b"PAY")


def test_no_lcm_message_starts_like_an_envelope():
    assert not any(fp.startswith(signing.MAGIC) for fp in _DECODERS)


def _flip(data, i):
    out = bytearray(data)
    out[i] ^= 0x01
    return bytes(out)


GOOD = seal()
CASES = {
    "unsigned": codec.encode_probe("evil", 0),
    "wrong key": seal(EnvelopeCodec(OTHER_KEY)),
    "flipped payload byte": _flip(GOOD, 40),
    "flipped sender byte": _flip(GOOD, 6),
    "flipped MAC byte": _flip(GOOD, len(GOOD) - 1),
    "other channel": seal(channel="MRTM_ANNOUNCE"),
    "stale": seal(utime=NOW - 5.001),
    "future": seal(utime=NOW + 5.001),
    "oversized envelope": bytes(MAX_ENVELOPE) + GOOD[-35:],
    "oversized payload": bytes(MAX_PAYLOAD + 1) + GOOD[-(36 + 32 - 3):],
    "truncated MAC": GOOD[:-1],
    "truncated trailer": GOOD[-40:],
    "trailer alone": b"\x05\x02MRS" + bytes(32),
    "trailing junk": GOOD + b"\0",
    "empty sender": GOOD[:-37] + b"\x00" + GOOD[-36:],
    "random bytes": bytes(range(200)),
    "newer version": GOOD[:-36] + b"\x03" + GOOD[-35:],
}
REASON = {"unsigned": "unsigned", "wrong key": "bad_signature",
          "flipped payload byte": "bad_signature", "flipped sender byte": "bad_signature",
          "flipped MAC byte": "bad_signature", "other channel": "bad_signature",
          "stale": "stale", "future": "future", "oversized envelope": "oversized",
          "oversized payload": "oversized", "truncated MAC": "unsigned",
          "truncated trailer": "truncated", "trailer alone": "truncated",
          "trailing junk": "unsigned", "empty sender": "garbage", "random bytes": "unsigned",
          "newer version": "bad_version"}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_message_is_dropped_and_counted(team, case):
    rx, _, raw, inbox, _ = team
    raw.publish(CHAN, CASES[case])
    wait_until(lambda: sum(rx.counters.dropped.values()) == 1)
    assert rx.counters.dropped == {REASON[case]: 1}
    raw.publish(CHAN, GOOD)                     # the bus still works after it
    assert inbox.wait(1) == [(CHAN, b"hello")]


def test_every_reason_is_documented():
    assert set(REASON.values()) <= set(signing.REASONS)


def test_replay_of_a_captured_envelope_is_dropped(team):
    rx, tx, raw, inbox, _ = team
    captured = []
    raw.subscribe(CHAN, lambda c, d: captured.append(d))
    tx.publish(CHAN, b"book Office-7412")
    inbox.wait(1)
    wait_until(lambda: captured)
    raw.publish(CHAN, captured[0])
    wait_until(lambda: rx.counters.dropped.get("replayed") == 1)
    assert len(inbox.got) == 1


def _guard(clock=None, **kw):
    return ReplayGuard(5.0, clock or Clock(), **kw)


def _env(seq, utime=NOW, sender="tank", boot=b"B" * 8):
    return Envelope(sender, boot, seq, int(utime * 1e6), b"")


def _takes(guard, env):
    try:
        guard.check(env)
        return True
    except EnvelopeError as exc:
        return exc.reason


def test_reordered_within_the_window_taken_once():
    g = _guard()
    order = [5, 3, 4, 3, 5, 1, 6, 6, 2]
    assert [_takes(g, _env(s)) for s in order] == \
        [True, True, True, "replayed", "replayed", True, True, "replayed", True]
    top = 6 + REPLAY_WINDOW
    assert _takes(g, _env(top)) is True
    assert _takes(g, _env(top - REPLAY_WINDOW + 1)) is True      # still inside the window
    assert _takes(g, _env(top - REPLAY_WINDOW)) == "replayed"    # fell out of it


def test_restarted_sender_is_taken_at_once_and_its_old_boot_cannot_be_replayed(team):
    rx, _, raw, inbox, clock = team
    bus = raw._bus
    old = SignedTransport(bus.transport(), KEY, "cobot2", clock=clock, window_s=5.0)
    sent = []
    raw.subscribe("R", lambda c, d: sent.append(d))
    for i in range(3):
        old.publish("R", b"old %d" % i)
    old.close()
    inbox.wait(3)
    new = SignedTransport(bus.transport(), KEY, "cobot2", clock=clock, window_s=5.0)
    assert new.boot_id != old.boot_id
    new.publish("R", b"new 0")                 # sequence 1 again, a new boot: taken
    assert inbox.wait(4)[3] == ("R", b"new 0")
    wait_until(lambda: len(sent) == 4)
    raw.publish("R", sent[0])                  # replay of the old boot while remembered
    wait_until(lambda: rx.counters.dropped.get("replayed") == 1)
    clock.t += 5.0 + signing.EXPIRY_MARGIN_S + 1.0
    raw.publish("R", sent[1])                  # once forgotten, the clock refuses it
    wait_until(lambda: rx.counters.dropped.get("stale") == 1)
    new.publish("R", b"new 1")
    assert inbox.wait(5)[4] == ("R", b"new 1")
    new.close()


def test_old_boots_are_forgotten_after_the_window():
    clock = Clock()
    g = _guard(clock)
    for i in range(10):
        g.check(_env(1, sender=f"r{i}", boot=bytes([i]) * 8))
    assert len(g) == 10
    clock.t += 5.0 + signing.EXPIRY_MARGIN_S + 0.5
    g.check(_env(1, utime=clock.t, boot=b"N" * 8))
    assert len(g) == 1


def test_full_replay_table_refuses_new_senders_not_known_ones():
    g = _guard(max_peers=2)
    g.check(_env(1, sender="a"))
    g.check(_env(1, sender="b"))
    assert _takes(g, _env(1, sender="c")) == "too_many_senders"
    assert _takes(g, _env(2, sender="a")) is True


def test_one_sender_cycling_boot_ids_fills_only_its_own_share():
    g = _guard(max_peers=signing.BOOTS_PER_SENDER + 1)
    for i in range(100):                       # a member restarting, or pretending to
        assert _takes(g, _env(1, utime=NOW + i * 1e-3, sender="cobot3",
                              boot=i.to_bytes(8, "big"))) is True
    assert len(g) == signing.BOOTS_PER_SENDER
    assert _takes(g, _env(1, sender="cobot1", boot=b"R" * 8)) is True   # a restarted robot
    # the newest boots of the cycling one are kept: its latest messages still not replayable
    assert _takes(g, _env(1, utime=NOW + 99e-3, sender="cobot3",
                          boot=(99).to_bytes(8, "big"))) == "replayed"


def test_publish_refuses_an_oversized_payload(team):
    _, tx, _, _, _ = team
    tx.publish(CHAN, bytes(MAX_PAYLOAD))       # the largest allowed
    with pytest.raises(EnvelopeError) as err:
        tx.publish(CHAN, bytes(MAX_PAYLOAD + 1))
    assert err.value.reason == "oversized"


def test_a_raising_handler_does_not_stop_delivery(team):
    rx, tx, _, inbox, _ = team
    calls = []

    def broken(channel, data):
        calls.append(data)
        raise RuntimeError("handler bug")
    rx.subscribe("BROKEN", broken)
    tx.publish("BROKEN", b"1")
    tx.publish("BROKEN", b"2")
    inbox.wait(2)
    wait_until(lambda: len(calls) == 2)
    assert rx.counters.dropped == {}


def test_short_key_and_bad_sender_are_refused():
    bus = MemoryBus()
    with pytest.raises(ValueError, match="at least 32 bytes"):
        SignedTransport(bus.transport(), b"short", "tank")
    with pytest.raises(ValueError, match="sender id"):
        SignedTransport(bus.transport(), KEY, "")
    with pytest.raises(ValueError, match="window_s"):
        SignedTransport(bus.transport(), KEY, "tank", window_s=0)


def test_macs_are_compared_in_constant_time(monkeypatch):
    seen = []
    real = hmac.compare_digest
    monkeypatch.setattr(signing.hmac, "compare_digest", lambda a, b: seen.append(1) or real(a, b))
    EnvelopeCodec(KEY).open(CHAN, GOOD)
    assert seen


def test_signing_imports_neither_lcm_nor_rospy():
    code = ("import sys, mrtm.security.signing, mrtm.security.keys; "
            "print(sorted({'lcm', 'rospy'} & set(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
