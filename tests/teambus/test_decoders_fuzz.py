"""A short fuzz of every team-bus decoder (the decoder table), and property tests of the
signed receive path."""
import json

from hypothesis import given, settings
from hypothesis import strategies as st

from mrtm.teambus import MemoryBus, channels
from mrtm.benchmarks.fuzz import fuzz_decoders, main
from mrtm.wire import decoders
from mrtm.security.signing import (REPLAY_WINDOW, Envelope, EnvelopeCodec, EnvelopeError,
                              ReplayGuard, SignedTransport)
from mrtm.wire import codec

KEY = b"k" * 32
NOW = 1_700_000_000.0
ENVELOPES = EnvelopeCodec(KEY)
SEEDS = decoders.samples()


def test_short_fuzz_has_no_crashes():
    r = fuzz_decoders(3000, seed=7)
    assert r["crashes"] == 0, r["findings"]
    assert r["inputs"] == 3000 and r["calls"] == 3000 * len(r["decoders"])
    assert set(r["decoders"]) == {"call (no channel)", "envelope.open", "signed.receive",
                                  "signed.pipeline"} | {d.name for d in decoders.DECODERS}
    assert all(r["per_decoder"][d.name]["decoded"] > 0 for d in decoders.DECODERS)
    # (oversized envelopes, over 64 KiB, are tried in test_signing's cases, not here)
    want = {"malformed", "truncated", "unknown_type", "bad_signature", "garbage", "unsigned",
            "stale", "future"}
    assert want <= set(r["rejected_by_reason"]), r["rejected_by_reason"]


def test_the_table_has_a_decoder_for_every_channel_and_every_kind_decodes():
    from mrtm.teambus import channels
    named = [channels.request("MRTM_", "a", "Escort", "escort"), channels.ack("MRTM_", "a"),
             channels.reply("MRTM_", "a", "Escort", "escort"), channels.ANNOUNCE,
             channels.PROBE, channels.collab("a"), channels.STATUS, channels.command("a")]
    assert all(decoders.decoder_for(c) is not None for c in named)
    kinds = {decoders.decode_message(chan, data)[0] for chan, data in SEEDS}
    assert {"request", "reply", "ack", "announce", "probe", "guide_status",
            "guide_command"} <= kinds
    assert {k for k in kinds if k.startswith("collab:")} == {
        f"collab:{k}" for k in ("Beat", "ContextRequest", "Context", "Give", "Accept",
                                  "Refuse", "Take", "Commit", "Ack")}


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
    assert {f["target"] for f in r["findings"]} >= {"call", "signed.pipeline"}
    assert "KeyError: 'planted'" in r["findings"][0]["error"]


def test_a_decoder_added_to_the_table_is_fuzzed(monkeypatch):
    def decode(data, channel):
        kind, sep, sender = bytes(data).partition(b":")
        if not sep or not kind.isalpha():
            raise codec.DecodeError("malformed", "not a toy message")
        return kind.decode("ascii"), sender.decode("utf-8")   # lets UnicodeDecodeError out
    toy = decoders.Decoder("toy", "TOY", decode, lambda: [("TOY", b"Beat:cobot1")],
                           lambda kind, value, channel, sender, entry: None)
    monkeypatch.setattr(decoders, "DECODERS", decoders.DECODERS + (toy,))
    r = fuzz_decoders(1000, seed=3)     # enough inputs to reach the toy among the samples
    assert "toy" in r["decoders"] and r["crashes"] > 0
    assert any(f["target"] == "toy" for f in r["findings"])


def test_a_number_that_is_not_finite_is_refused_where_it_would_reach_the_page():
    """NaN or an infinity in an announce's position or a member's coverage: malformed,
    dropped and counted like any other (JSON has no such numbers: the page would stop)."""
    import math

    import pytest

    from mrtm.collab.status import GuideStatus, Member
    from mrtm.core.registry import Announce, Position
    from mrtm.wire import collab_codec

    for bad in (math.nan, math.inf, -math.inf):
        a = Announce("cobot1", "companion", frozenset(), True, Position("Office-7001", 7, bad,
                                                                        0.0), 1, 3.0, {}, "")
        with pytest.raises(codec.DecodeError, match="not a finite") as e:
            codec.decode(codec.encode_announce(a, 1), channels.ANNOUNCE)
        assert e.value.reason == "malformed"
        s = GuideStatus("cobot1", group=(Member("v-1", coverage=bad),))
        with pytest.raises(codec.DecodeError, match="not a finite") as e:
            collab_codec.decode_status(collab_codec.encode_status(s))
        assert e.value.reason == "malformed"
    ok = Announce("cobot1", "companion", frozenset(), True, Position("Office-7001", 7, 1.5,
                                                                     -2.0), 1, 3.0, {}, "")
    assert codec.decode(codec.encode_announce(ok, 1), channels.ANNOUNCE)[1].position.x == 1.5
