"""The ``bandwidth`` part of results/bench.json: the team bus during the demo day (paper
§6.1: "no continuous bandwidth used. The spikes on the bandwidth consumption were at a
maximum of 1Kb/sec, and occurred during the CoBot requests").

``run()`` plays the demo day (``mrtm.demo.run``, every part a real process, the team bus
recorded by lcm-logger) into a folder of its own and reads its log with :func:`analyse`:

* per bridged call (a request and its copies, its reply, its ack, matched by caller and
  request id, whole signed envelopes): ``bytes_per_call`` and its parts, per method too;
* per second of the log (wall clock): ``demo_peak_bytes_s`` of all traffic and what made
  it, ``demo_peak_calls_bytes_s`` of the calls alone, ``demo_median_bytes_s`` (the
  continuous part: announces, guide beats and statuses); ``demo_by_kind``: messages, their
  size and rate, per kind of message over the whole log.

A call is acked only when it is still running 20 ms after it arrived
(``mrtm.bridge.rpc.ACK_DELAY_S``): a quick call travels as a request and a reply.

The demo day runs simulated time ``time_scale`` times faster than real time, so the tours'
own traffic (statuses, exchanges) is that much denser than on a real day; the calls and
the periodic traffic are not.
"""
from __future__ import annotations

import json
import logging
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from mrtm.paths import ROOT
from mrtm.teambus import channels

log = logging.getLogger(__name__)

__all__ = ["PAPER_PEAK_BITS_S", "analyse", "run"]

#: The paper's peak, "1Kb/sec", read as a kilobit a second (as a kilobyte it is 1,024 B/s).
PAPER_PEAK_BITS_S = 1000


def _role(channel: str) -> str | None:
    return channels.kind_of_call(channels.TEAM_PREFIX, channel)


def _call_key(channel: str, kind: str, value) -> tuple[tuple[str, str], str]:
    """((caller, request id), Interface.method) of a request, reply or ack."""
    if kind == "request":
        req = value[0]
        return (req.caller, req.id), f"{req.interface}.{req.method}"
    caller = channel.split(".")[1]
    rid = value.id if kind == "reply" else value[0]
    method = ".".join(channel.split(".")[2:4]) if kind == "reply" else ""
    return (caller, rid), method


def _parts(calls: list[dict]) -> dict:
    n = len(calls)
    out = {"calls": n}
    for role in ("request", "reply", "ack"):
        out[f"{role}_bytes"] = round(sum(c[role] for c in calls) / n, 1) if n else None
    out["bytes_per_call"] = round(sum(c["request"] + c["reply"] + c["ack"]
                                      for c in calls) / n, 1) if n else None
    # the LCM structs alone; the rest is the envelopes' signatures, senders and counters
    out["payload_bytes_per_call"] = round(sum(c["payload"] for c in calls) / n, 1) if n \
        else None
    return out


def analyse(log_path, opener) -> dict:
    """The bandwidth figures of one team-bus log (see module)."""
    from mrtm.wire.logs import read_team_log
    per_s: dict[int, int] = {}
    calls_per_s: dict[int, int] = {}
    kinds_per_s: dict[int, dict[str, int]] = {}
    kinds: dict[str, list[int]] = {}              # kind -> [messages, bytes]
    calls: dict[tuple[str, str], dict] = {}
    first = last = None
    undecoded = copies = 0
    for event in read_team_log(log_path, opener):
        size, sec = event.size, event.utime // 1_000_000
        first = event.utime if first is None else first
        last = event.utime
        per_s[sec] = per_s.get(sec, 0) + size
        kind, value, payload = event.kind, event.value, event.payload
        undecoded += kind is None
        bucket = kinds_per_s.setdefault(sec, {})
        bucket[kind or "undecoded"] = bucket.get(kind or "undecoded", 0) + size
        count = kinds.setdefault(kind or "undecoded", [0, 0])
        count[0] += 1
        count[1] += size
        role = _role(event.channel)
        if role is None:
            continue
        calls_per_s[sec] = calls_per_s.get(sec, 0) + size
        if kind != role:
            continue
        key, method = _call_key(event.channel, kind, value)
        call = calls.setdefault(key, {"method": "", "request": 0, "reply": 0, "ack": 0,
                                      "payload": 0, "sent": 0})
        call["method"] = call["method"] or method
        call[role] += size
        call["payload"] += len(payload)
        if role == "request":
            call["sent"] += 1
            copies += call["sent"] > 1
    if first is None:
        raise ValueError(f"{log_path}: no team-bus message in the log")
    whole = [c for c in calls.values() if c["request"] and c["reply"]]
    by_method: dict[str, list[dict]] = {}
    for c in whole:
        by_method.setdefault(c["method"], []).append(c)
    peak_s = max(per_s, key=per_s.get)
    seconds = max(1.0, (last - first) / 1e6)
    every = [per_s.get(s, 0) for s in range(first // 1_000_000, last // 1_000_000 + 1)]
    peak = per_s[peak_s]
    return {
        **_parts(whole),
        "by_method": {m: _parts(cs) for m, cs in sorted(by_method.items())},
        "requests_resent": copies,
        "calls_unanswered": len(calls) - len(whole),
        "demo_peak_bytes_s": peak,
        "demo_peak_kbit_s": round(peak * 8 / 1000, 2),
        "demo_peak_at_s": peak_s - first // 1_000_000,     # seconds into the log
        "demo_peak_bytes_by_kind": dict(sorted(kinds_per_s[peak_s].items(),
                                               key=lambda kv: -kv[1])),
        "demo_peak_calls_bytes_s": max(calls_per_s.values(), default=0),
        "demo_median_bytes_s": statistics.median(every),
        "demo_mean_bytes_s": round(sum(per_s.values()) / seconds, 1),
        "demo_seconds": round(seconds, 1),
        "demo_by_kind": {k: {"messages": n, "bytes_each": round(b / n, 1),
                             "bytes_s": round(b / seconds, 1)}
                         for k, (n, b) in sorted(kinds.items(), key=lambda kv: -kv[1][1])},
        "demo_messages_undecoded": undecoded,
        "paper_peak_bits_s": PAPER_PEAK_BITS_S,
        "paper_peak_bytes_s": PAPER_PEAK_BITS_S / 8,
    }


def _unmeasured(why: str) -> dict:
    return {"bytes_per_call": None, "demo_peak_bytes_s": None,
            "bytes_per_call_why": why, "demo_peak_bytes_s_why": why}


def run(out: Path | None = None, timeout_s: float = 400.0) -> dict:
    """Play the demo day (inside the benchmark's private network namespace) and analyse
    its team bus. ``out``: where the day's results go (a temporary folder if None)."""
    if os.environ.get("MRTM_ISOLATED") != "1":
        return _unmeasured("needs a private network namespace: run make bench")
    with tempfile.TemporaryDirectory(prefix="mrtm-bandwidth-") as tmp:
        day = Path(out) if out is not None else Path(tmp) / "demo"
        proc = subprocess.run([sys.executable, "-m", "mrtm.demo.run", "--out", str(day),
                               "--host-port", "0"], cwd=ROOT, capture_output=True, text=True,
                              timeout=timeout_s)
        if proc.returncode != 0:
            return _unmeasured(f"the demo day failed ({proc.returncode}): "
                               f"{proc.stderr[-300:]}")
        from mrtm.wire.logs import log_opener
        result = analyse(day / "team_bus.lcmlog", log_opener(day / "roster.json"))
        summary = json.loads((day / "summary.json").read_text())
    result["demo_time_scale"] = summary.get("time_scale")
    result["demo_visitors"] = summary.get("visitors")
    return result
