"""A short fuzz of every bus decoder, and property tests of the signed receive path."""
import importlib.util
import json

from hypothesis import given, settings
from hypothesis import strategies as st

from mrtm.bus import MemoryBus
from mrtm.bus.fuzz import fuzz_decoders, main, seed_messages
from mrtm.bus.signing import (REPLAY_WINDOW, Envelope, EnvelopeCodec, EnvelopeError,
                              ReplayGuard, SignedTransport)
from mrtm.lcmbus import codec

KEY = b"k" * 32
NOW = 1_700_000_000.0
ENVELOPES = EnvelopeCodec(KEY)
SEEDS = seed_messages()


def test_short_fuzz_has_no_crashes():
    r = fuzz_decoders(3000, seed=7)
    assert r["crashes"] == 0, r["findings"]
    assert r["inputs"] == 3000 and r["calls"] == 3000 * len(r["decoders"])
    assert {"codec.decode", "codec.decode+channel", "envelope.open", "signed.receive",
            "signed.pipeline"} <= set(r["decoders"])
    assert r["decoded"] > 0
    if importlib.util.find_spec("mrtm.lcmbus.collab_codec"):
        assert "collab.decode" in r["decoders"]
    # (oversized envelopes, over 64 KiB, are tried in test_signing's cases, not here)
    want = {"malformed", "truncated", "unknown_type", "bad_signature", "garbage", "unsigned",
            "stale", "future"}
    assert want <= set(r["rejected_by_reason"]), r["rejected_by_reason"]


def test_seeds_cover_every_kind_and_decode():
    kinds = {codec.decode(data, chan)[0] for chan, data in SEEDS}
    assert kinds == {"request", "reply", "ack", "announce", "probe"}


def test_fuzz_command_prints_json(capsys):
    assert main(["--n", "300", "--seed", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["inputs"] == 300 and out["crashes"] == 0


def _receiver():
    t = SignedTransport(MemoryBus().transport(), KEY, "rx", clock=lambda: NOW)
    return t, ReplayGuard(10.0, lambda: NOW)


@settings(max_examples=300, deadline=None)
@given(data=st.binary(max_size=400), channel=st.sampled_from([c for c, _ in SEEDS] + [""]))
def test_random_bytes_never_crash_a_decoder(data, channel):
    for call in (lambda: codec.decode(data), lambda: codec.decode(data, channel)):
        try:
            call()
        except codec.DecodeError:
            pass
    try:
        ENVELOPES.open(channel, data)
    except EnvelopeError:
        pass
    rx, guard = _receiver()
    assert rx.receive(channel, b"MRS\x01" + data, lambda c, d: None, guard) in (True, False)
    assert "internal_error" not in rx.counters.dropped


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_any_change_to_a_signed_message_is_refused(data):
    chan, payload = data.draw(st.sampled_from(SEEDS))
    good = ENVELOPES.seal(chan, "tank", b"B" * 8, 1, int(NOW * 1e6), payload)
    i = data.draw(st.integers(0, len(good) - 1))
    bit = data.draw(st.integers(0, 7))
    bad = bytearray(good)
    bad[i] ^= 1 << bit
    rx, guard = _receiver()
    got = []
    assert rx.receive(chan, bytes(bad), lambda c, d: got.append(d), guard) is False
    assert not got and sum(rx.counters.dropped.values()) == 1
    assert rx.receive(chan, good, lambda c, d: got.append(d), guard) is True
    assert got == [payload]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(1, 3 * REPLAY_WINDOW), max_size=120))
def test_replay_guard_matches_its_model(seqs):
    """Taken exactly when unseen and less than REPLAY_WINDOW below the highest seen."""
    guard = ReplayGuard(10.0, lambda: NOW)
    seen, top = set(), None
    for s in seqs:
        want = s not in seen and (top is None or top - s < REPLAY_WINDOW)
        try:
            guard.check(Envelope("tank", b"B" * 8, s, int(NOW * 1e6), b""))
            took = True
        except EnvelopeError as exc:
            assert exc.reason == "replayed"
            took = False
        assert took == want, (s, sorted(seen), top)
        if took:
            seen.add(s)
            top = s if top is None else max(top, s)


def test_the_fuzzer_reports_a_planted_crash(monkeypatch):
    real = codec.decode

    def buggy(data, channel=None):
        if len(data) % 7 == 3:
            raise KeyError("planted")
        return real(data, channel)
    monkeypatch.setattr(codec, "decode", buggy)
    r = fuzz_decoders(300, seed=1)
    assert r["crashes"] > 0
    assert {f["target"] for f in r["findings"]} >= {"codec.decode", "signed.pipeline"}
    assert "KeyError: 'planted'" in r["findings"][0]["error"]


def test_a_collab_codec_is_fuzzed_when_present(monkeypatch):
    import importlib.machinery
    import sys
    import types

    fake = types.ModuleType("mrtm.lcmbus.collab_codec")
    fake.__spec__ = importlib.machinery.ModuleSpec("mrtm.lcmbus.collab_codec", None)
    fake.DecodeError = codec.DecodeError
    fake.encode = lambda msg: type(msg).__name__.encode() + b":" + msg.sender.encode()

    def decode(data):
        kind, sep, sender = bytes(data).partition(b":")
        if not sep or not kind.isalpha():
            raise codec.DecodeError("malformed", "not a collab message")
        return kind.decode("ascii"), sender.decode("utf-8")
    fake.decode = decode
    monkeypatch.setitem(sys.modules, "mrtm.lcmbus.collab_codec", fake)
    r = fuzz_decoders(500, seed=2)
    assert r["collab_codec"] and "collab.decode" in r["decoders"]
    assert r["crashes"] > 0        # this toy codec lets UnicodeDecodeError escape
    assert any(f["target"] == "collab.decode" for f in r["findings"])
