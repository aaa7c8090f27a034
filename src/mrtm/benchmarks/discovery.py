"""The ``discovery`` part of results/bench.json: what a team of 5, 20 and 50 MRTMs costs on
one signed LCM team bus, and how fast a newcomer sees it.

For each size: the team's idle traffic (every message on the bus, bytes with the channel
name, for ``IDLE_S``) per robot and second; then a newcomer joins (it probes): the burst on
the bus in the second after its probe (bytes, messages), how the team's answers spread over
that second (first to last, and the most in any 50 ms), and the time until the newcomer's
registry holds everyone. The
same team answering probes at once (``probe_spread_per_robot_s = 0``, as before answers were
spread) is measured in the same run as the baseline. The MRTMs run in this process, each
with a transport of its own, as many processes would use the bus.
"""
from __future__ import annotations

import tempfile
import threading
import time
from pathlib import Path

from mrtm.bridge.config import parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.teambus import channels
from mrtm.security.keys import generate_key
from mrtm.teambus.transports import open_transport
from mrtm.wire.opener import open_team_bus
from mrtm.launch import unique_lcm_url

__all__ = ["run"]

SIZES = (5, 20, 50)
PERIOD_S, LEASE_S = 2.0, 6.0
IDLE_S = 3 * PERIOD_S
BURST_S = 1.0


class _Tap:
    """Every message on the bus, timed (the bare transport: what travels)."""

    def __init__(self, url: str):
        self.transport = open_transport(url)
        self.events: list[tuple[float, str, int]] = []
        self._lock = threading.Lock()
        self.transport.subscribe(".*", self._on)

    def _on(self, channel: str, data: bytes) -> None:
        with self._lock:
            self.events.append((time.monotonic(), channel, len(data) + len(channel)))

    def between(self, t0: float, t1: float) -> list[tuple[float, str, int]]:
        with self._lock:
            return [e for e in self.events if t0 <= e[0] < t1]

    def close(self) -> None:
        self.transport.close()


def _mrtm(url: str, key: Path, name: str, spread: float | None) -> Mrtm:
    cfg = parse_config({"robot": name, "kind": "agent", "team_bus": url, "lease_s": LEASE_S,
                        "announce_period_s": PERIOD_S, "team_key_file": str(key)}, name)
    bus = open_team_bus(url, name, str(key))
    m = Mrtm(cfg, bus.transport, {}, sealer=bus.sealer)
    if spread is not None:
        m.probe_spread_per_robot_s = spread
    return m.start()


def _team(n: int, key: Path, spread: float | None) -> dict:
    url = unique_lcm_url()
    tap = _Tap(url)
    team = [_mrtm(url, key, f"r{i:02d}", spread) for i in range(n)]
    try:
        end = time.monotonic() + 30
        while any(len(m.registry.entries(time.time())) < n - 1 for m in team):
            if time.monotonic() > end:
                raise TimeoutError(f"a team of {n} did not find itself in 30 s")
            time.sleep(0.05)
        time.sleep(PERIOD_S)                     # past the joining probes' answers
        t0 = time.monotonic()
        time.sleep(IDLE_S)
        idle = sum(b for _, _, b in tap.between(t0, t0 + IDLE_S))
        joined = time.monotonic()
        newcomer = _mrtm(url, key, "newcomer", spread)
        try:
            seen_all = None
            while time.monotonic() - joined < 2 * LEASE_S:
                if len(newcomer.registry.entries(time.time())) >= n:
                    seen_all = time.monotonic() - joined
                    break
                time.sleep(0.005)
            time.sleep(max(0.0, joined + BURST_S - time.monotonic()))
            burst = tap.between(joined, joined + BURST_S)
            answers = [t for t, ch, _ in burst if ch == channels.ANNOUNCE]
        finally:
            newcomer.stop()
            newcomer.transport.close()
    finally:
        for m in team:
            m.stop()
            m.transport.close()
        tap.close()
    return {"robots": n, "announce_period_s": PERIOD_S,
            "idle_bytes_s_per_robot": round(idle / IDLE_S / n, 1),
            "probe_burst_bytes": sum(b for _, _, b in burst),
            "probe_burst_messages": len(burst),
            "answers_spread_s": round(max(answers) - min(answers), 3) if answers else None,
            "answers_peak_in_50ms": max((sum(1 for u in answers if t <= u < t + 0.05)
                                         for t in answers), default=0),
            "newcomer_sees_all_s": None if seen_all is None else round(seen_all, 3),
            **({} if seen_all is not None else {
                "newcomer_sees_all_s_why": f"not everyone within {2 * LEASE_S:g} s"})}


def run(sizes=SIZES) -> dict:
    key = Path(tempfile.mkdtemp(prefix="mrtm-discovery-")) / "team.key"
    generate_key(key)
    teams, at_once = [], []
    for n in sizes:
        teams.append(_team(n, key, None))
        at_once.append(_team(n, key, 0.0))
    return {"teams": teams, "baseline_answers_at_once": at_once}
