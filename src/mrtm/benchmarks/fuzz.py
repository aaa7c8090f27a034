"""Fuzz every decoder of the team bus with random and mutated messages.

Targets, each fed every input: every decoder of ``mrtm.wire.decoders.DECODERS`` (on one of
its own channels), the call codec without a channel, the envelope parser
(``EnvelopeCodec.open``), and the SignedTransport receive path (mutated envelopes, and
freshly signed mutated payloads decoded by channel behind it). A decoder may decode or
raise DecodeError, the envelope parser EnvelopeError; the receive path may deliver or count
a drop, never raise. Anything else is a finding. ``python -m mrtm.benchmarks.fuzz --n 100000``.
"""
from __future__ import annotations

import argparse
import json
import logging
import random
import struct
import sys
import time
import traceback
from collections import Counter

from mrtm.teambus import channels as bus_channels

from mrtm.security.signing import (MAX_PAYLOAD, EnvelopeCodec, EnvelopeError, ReplayGuard,
                               SignedTransport)

__all__ = ["fuzz_decoders", "Mutator", "main"]

log = logging.getLogger(__name__)

_KEY = bytes(range(32))
_NOW = 1_700_000_000.0
_INTERESTING32 = (0, 1, 2, 7, 8, 0x7F, 0x80, 0xFF, 0x100, 0xFFFF, 0x7FFFFFFF, 0x80000000,
                  0xFFFFFFFE, 0xFFFFFFFF)
_INTERESTING8 = (0, 1, 0x7F, 0x80, 0xFF)
_MAX_FINDINGS = 20
#: Edge values a field mutation writes, by LCM type.
_EDGES = {
    "string": ("", "\x00", "x" * 3000, "nan", "2011-13-45T99:99", "9999-12-31T23:59:59-23:59",
               "0001-01-01T00:00:00+23:59", "1e400", "\u00e9\u4e2d", "Escort", "cobot1"),
    "int8_t": (0, -1, 1, 127, -128), "int16_t": (0, -1, 32767, -32768),
    "int32_t": (0, -1, 1, 2 ** 31 - 1, -2 ** 31), "int64_t": (0, -1, 2 ** 63 - 1, -2 ** 63),
    "float": (0.0, -0.0, float("nan"), float("inf"), -float("inf"), 3.4e38, -1.0),
    "double": (0.0, float("nan"), float("inf"), -float("inf"), 1e308, -1e308),
    "boolean": (True, False), "byte": (0, 255),
}


class Mutator:
    """Random and mutated byte strings from a corpus of valid messages."""

    def __init__(self, rng: random.Random, corpus: list[bytes], prefixes: list[bytes],
                 classes: dict | None = None):
        self.rng = rng
        self.corpus = corpus
        self.prefixes = prefixes      # valid starts (LCM fingerprints, envelope magic)
        self.classes = classes or {}   # LCM fingerprint -> struct class, for field()
        self.ops = (self.truncate, self.flip_bits, self.set_bytes, self.length_field,
                    self.append_junk, self.insert_delete, self.splice, self.random_bytes,
                    self.prefixed_random, self.field, self.unchanged)
        self.weights = (3, 4, 2, 4, 2, 2, 1, 1, 2, 3 if classes else 0, 0.2)

    def __call__(self) -> tuple[str, bytes, bytes]:
        """``(operation, original, mutated)``."""
        op = self.rng.choices(self.ops, self.weights)[0]
        base = self.rng.choice(self.corpus)
        return op.__name__, base, op(base)

    def truncate(self, b):
        return b[:self.rng.randrange(len(b))] if b else b

    def flip_bits(self, b):
        out = bytearray(b)
        for _ in range(self.rng.choice((1, 1, 2, 3, 8))):
            if out:
                out[self.rng.randrange(len(out))] ^= 1 << self.rng.randrange(8)
        return bytes(out)

    def set_bytes(self, b):
        out = bytearray(b)
        for _ in range(self.rng.randrange(1, 4)):
            if out:
                out[self.rng.randrange(len(out))] = self.rng.choice(_INTERESTING8)
        return bytes(out)

    def length_field(self, b):
        """Overwrite a 4-byte word that reads as a small number (a likely length or count)
        or a lone byte (LCM's int8 counts) with an edge value."""
        if len(b) < 12:
            return self.set_bytes(b)
        out = bytearray(b)
        rng = self.rng
        for _ in range(8):
            i = rng.randrange(8, len(b) - 3)
            word = int.from_bytes(out[i:i + 4], "big")
            if word <= len(b):
                value = rng.choice(_INTERESTING32 + (word + 1, max(word - 1, 0), word * 2,
                                                     len(b), len(b) - i))
                out[i:i + 4] = (value & 0xFFFFFFFF).to_bytes(4, "big")
                return bytes(out)
        out[rng.randrange(8, len(b))] = rng.choice(_INTERESTING8)
        return bytes(out)

    def append_junk(self, b):
        return b + self.rng.randbytes(self.rng.choice((1, 2, 8, 33, 300)))

    def insert_delete(self, b):
        i = self.rng.randrange(len(b) + 1)
        if self.rng.random() < 0.5 and b:
            return b[:i] + b[i + self.rng.randrange(1, 9):]
        return b[:i] + self.rng.randbytes(self.rng.randrange(1, 9)) + b[i:]

    def splice(self, b):
        other = self.rng.choice(self.corpus)
        return b[:self.rng.randrange(len(b) + 1)] + other[self.rng.randrange(len(other) + 1):]

    def random_bytes(self, b):
        return self.rng.randbytes(self.rng.choice((0, 1, 4, 7, 8, 9, 16, 64, 256, 2000)))

    def prefixed_random(self, b):
        return self.rng.choice(self.prefixes) + self.rng.randbytes(self.rng.randrange(0, 160))

    def field(self, b):
        """Decode a valid struct, set one or two fields to edge values, encode again."""
        cls = self.classes.get(b[:8])
        if cls is None:
            return self.flip_bits(b)
        try:
            msg = cls.decode(b)
        except (ValueError, struct.error):
            return self.flip_bits(b)
        for _ in range(self.rng.choice((1, 1, 2))):
            self._set_field(msg, 0)
        try:
            return msg.encode()
        except (ValueError, TypeError, IndexError, OverflowError, AssertionError,
                struct.error, AttributeError):
            return self.flip_bits(b)

    def _set_field(self, msg, depth):
        names = msg.__slots__
        i = self.rng.randrange(len(names))
        name, typ = names[i], msg.__typenames__[i]
        value = getattr(msg, name)
        if typ in _EDGES:
            if isinstance(value, list):
                if value:
                    value[self.rng.randrange(len(value))] = self.rng.choice(_EDGES[typ])
            else:
                setattr(msg, name, self.rng.choice(_EDGES[typ]))
        elif isinstance(value, list):
            if value and depth < 3:
                self._set_field(self.rng.choice(value), depth + 1)
        elif hasattr(value, "__slots__") and depth < 3:
            self._set_field(value, depth + 1)

    def unchanged(self, b):
        return b


class _Target:
    """One decoder: counts, and the exceptions it may raise."""

    def __init__(self, name, call, allowed):
        self.name, self.call, self.allowed = name, call, allowed
        self.decoded = 0
        self.rejected = Counter()


class _Tap:
    """An inner transport that goes nowhere: the fuzzer calls ``receive`` itself."""

    def publish(self, channel, data):
        pass

    def subscribe(self, pattern, handler):
        pass

    def close(self):
        pass


def _lcm_classes() -> dict:
    """LCM fingerprint -> struct class, for every generated ``mrtm_lcm`` type."""
    import mrtm_lcm
    out = {}
    for value in vars(mrtm_lcm).values():
        if isinstance(value, type) and hasattr(value, "_get_packed_fingerprint"):
            out[value._get_packed_fingerprint()] = value
    return out


def fuzz_decoders(n: int, seed: int) -> dict:
    """Feed ``n`` inputs to every bus decoder; counts, and ``crashes`` (must be 0) with the
    first findings (target, operation, exception, input hex)."""
    from mrtm.wire import codec
    from mrtm.wire.codec import DecodeError
    from mrtm.wire.decoders import DECODERS, decode_message, samples

    rng = random.Random(seed)
    seeds = samples()
    own_channels = {d.name: [c for c, _ in d.encode_samples()] for d in DECODERS}
    channels = [c for c, _ in seeds] + ["", "X", bus_channels.TEAM_PREFIX + "REQ.a.b",
                                        bus_channels.TEAM_PREFIX + "REP..."]
    corpus = [d for _, d in seeds]
    classes = _lcm_classes()
    prefixes = list(classes) + [b"MRS\x01"]
    mutate = Mutator(rng, corpus, prefixes, classes)

    clock = [_NOW]
    receiver = SignedTransport(_Tap(), _KEY, "fuzzer", clock=lambda: clock[0], window_s=5.0)
    piped = SignedTransport(_Tap(), _KEY, "fuzzer", clock=lambda: clock[0], window_s=5.0)
    sender = SignedTransport(_Tap(), _KEY, "fuzz-peer", clock=lambda: clock[0], window_s=5.0)
    envelopes = EnvelopeCodec(_KEY)
    env_corpus = []
    for i, (chan, data) in enumerate(seeds):
        env_corpus.append(envelopes.seal(chan, "cobot1", b"B" * 8, i + 1, int(_NOW * 1e6), data))
    env_mutate = Mutator(rng, env_corpus, [b"MRS\x01", b"MRS\x02", b"MRS"])

    escaped = []
    payloads = Counter()

    def codec_handler(channel, payload):
        try:
            decode_message(channel, payload)
            payloads["decoded"] += 1
        except DecodeError as exc:
            payloads[exc.reason] += 1
        except Exception as exc:  # kept for the fuzzer: receive() would only log it
            escaped.append(exc)
    receiver_guard = ReplayGuard(5.0, lambda: clock[0])
    pipeline_guard = ReplayGuard(5.0, lambda: clock[0])
    delivered = []

    def record(channel, payload):
        delivered.append(payload)

    state = {"seq": 1}

    def signed_receive(data):
        delivered.clear()
        before = sum(receiver.counters.dropped.values())
        ok = receiver.receive(state["chan"], data, record, receiver_guard)
        dropped = sum(receiver.counters.dropped.values()) - before
        if ok != bool(delivered) or dropped != (not ok):
            raise AssertionError(f"delivered={ok} handler={bool(delivered)} drops={dropped}")
        if ok and data != state["original"]:
            raise AssertionError("an altered envelope was delivered (MAC bypass)")
        return ok

    def signed_pipeline(data):
        # a key holder sending a mutated payload: signed afresh, checked, then decoded
        chan = state["chan"]
        env = envelopes.seal(chan, "fuzz-peer", sender.boot_id, state["seq"],
                             int(clock[0] * 1e6), data[:MAX_PAYLOAD])
        state["seq"] += 1
        escaped.clear()
        ok = piped.receive(chan, env, codec_handler, pipeline_guard)
        if escaped:
            raise escaped[0]
        if not ok:
            raise AssertionError(f"a freshly signed message was dropped: {piped.counters.dropped}")
        return ok

    targets = [
        _Target("envelope.open", lambda d: envelopes.open(state["chan"], state["env"]),
                (EnvelopeError,)),
        _Target("signed.receive", lambda d: signed_receive(state["env"]), ()),
        _Target("signed.pipeline", signed_pipeline, ()),
        _Target("call (no channel)", lambda d: codec.decode(d), (DecodeError,)),
    ]
    for dec in DECODERS:
        targets.append(_Target(dec.name, lambda d, dec=dec: dec.decode(
            d, rng.choice(own_channels[dec.name])), (DecodeError,)))
    crashes = 0
    findings = []
    started = time.perf_counter()
    for i in range(n):
        op, _, data = mutate()
        state["chan"] = rng.choice(channels)
        env_op, original, env = env_mutate()
        if env_op == "unchanged" or rng.random() < 0.05:   # a valid one, fresh or replayed
            skew = rng.choice((0, 0, -9_000_000, 9_000_000))    # fresh, stale, future
            original = envelopes.seal(state["chan"], "cobot1", b"B" * 8, i + 1000,
                                      int(clock[0] * 1e6) + skew, data[:MAX_PAYLOAD])
            env = original if rng.random() < 0.8 else original + b"\0"
        state["env"], state["original"] = env, original
        for t in targets:
            try:
                result = t.call(data)
            except t.allowed as exc:
                t.rejected[getattr(exc, "reason", type(exc).__name__)] += 1
                continue
            except Exception as exc:  # the finding this fuzzer exists for
                crashes += 1
                if len(findings) < _MAX_FINDINGS:
                    on_env = t.name.startswith(("envelope", "signed.receive"))
                    raw = env if on_env else data
                    findings.append({"target": t.name, "operation": env_op if on_env else op,
                                     "error": f"{type(exc).__name__}: {exc}",
                                     "where": traceback.format_exc(limit=-2).splitlines()[-3:],
                                     "input_hex": raw[:512].hex()})
                continue
            if result is not False:
                t.decoded += 1
        if i % 1000 == 999:
            clock[0] += 0.001
    seconds = time.perf_counter() - started
    targets[1].rejected = receiver.counters.dropped
    targets[2].rejected = piped.counters.dropped
    rejected = Counter()
    for t in targets:
        rejected.update(t.rejected)
    return {
        "inputs": n, "seed": seed, "decoders": [t.name for t in targets],
        "calls": n * len(targets),
        "decoded": sum(t.decoded for t in targets),
        "rejected_by_reason": dict(rejected.most_common()),
        "pipeline_payloads": dict(payloads.most_common()),
        "per_decoder": {t.name: {"decoded": t.decoded, "rejected": dict(t.rejected)}
                        for t in targets},
        "corpus": len(corpus),
        "crashes": crashes, "findings": findings,
        "seconds": round(seconds, 3), "inputs_per_s": round(n / seconds) if seconds else None,
    }


def main(argv=None) -> int:
    """``python -m mrtm.benchmarks.fuzz [--n N] [--seed S]``: print the counts as JSON; exit 1 on
    any crash."""
    parser = argparse.ArgumentParser(prog="python -m mrtm.benchmarks.fuzz",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=100_000, help="inputs (default 100000)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    result = fuzz_decoders(args.n, args.seed)
    print(json.dumps(result, indent=2))
    return 1 if result["crashes"] else 0


if __name__ == "__main__":
    sys.exit(main())
