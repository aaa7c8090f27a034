"""The ``load`` part of results/bench.json: 20 robots' MRTMs on one signed team bus,
at least 200 calls/s for 60 s, spread over all of them; every reply accounted for,
latency percentiles, and each MRTM's memory sampled through the run (flat or not).
``run(team_transport="zenoh")``: the same team on Zenoh (``load_zenoh``), each MRTM a peer
listening on its own port and listing the others."""
from __future__ import annotations

import sys
import tempfile
import threading
import time
from pathlib import Path

from mrtm.benchmarks.stats import rss_mb, run_timed, summary_ms
from mrtm.bridge.config import derived_config
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.security.keys import generate_key
from mrtm.core.calls import IdGenerator, Request
from mrtm.wire.opener import open_team_bus
from mrtm.launch import ManagedProcess, unique_lcm_url
from mrtm.launch.team import TeamWatcher
from mrtm.zenohbus.team import peer_urls

__all__ = ["run"]

ROBOTS = 20
RATE = 220.0          # calls per second, aimed at (above the 200 target)
SECONDS = 60.0
CALLERS = 4


def run(robots: int = ROBOTS, rate: float = RATE, seconds: float = SECONDS,
        team_transport: str = "lcm") -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="mrtm-load-"))
    key = tmp / "team.key"
    generate_key(key)
    names = [f"agent{i:02d}" for i in range(robots)]
    if team_transport == "lcm":
        team = unique_lcm_url()
        urls = {n: team for n in names + ["load", "watcher"]}
    else:
        urls = peer_urls(names + ["load", "watcher"])
    procs = []
    for robot in names:
        cfg = derived_config("directory_agent", tmp, robot, team_bus=urls[robot],
                             team_key_file=str(key))
        procs.append(ManagedProcess([Path(sys.executable).parent / "mrtm-lcm", cfg],
                                    tmp / f"{robot}.log").start())
    try:
        for p in procs:
            p.wait_for_output("mrtm-lcm", 30)
        watcher = TeamWatcher(urls["watcher"], str(key))
        watcher.wait_for(set(names), 30)
        watcher.close()
        transport = open_team_bus(urls["load"], "load", str(key)).transport
        endpoints = [RpcEndpoint(transport, f"load{c}") for c in range(CALLERS)]
        results = {"ok": 0, "failed": 0, "lost": 0}
        latencies: list[float] = []
        lock = threading.Lock()
        memory: list[list[float]] = []
        stop = time.monotonic() + seconds
        period = CALLERS / rate

        def caller(c):
            ids = IdGenerator(f"load{c}")
            n = c
            next_at = time.monotonic()
            while time.monotonic() < stop:
                target = names[n % robots]
                n += CALLERS
                req = Request(ids(), f"load{c}", target, "Directory", "people2office",
                              {"personName": "Reid Simmons"}, time.time() + 2.0)
                t0 = time.perf_counter()
                try:
                    reply = endpoints[c].call(req, 0.5)
                    ok = reply.ok and reply.result.get("office") == "Office-3001"
                except Exception:  # a Timeout: no reply at all, which counts as lost
                    with lock:
                        results["lost"] += 1
                    continue
                with lock:
                    latencies.append(time.perf_counter() - t0)
                    results["ok" if ok else "failed"] += 1
                next_at += period
                time.sleep(max(0.0, next_at - time.monotonic()))

        def sampler():
            while time.monotonic() < stop:
                memory.append([rss_mb(p.pid) for p in procs])
                time.sleep(min(5.0, max(0.0, stop - time.monotonic())))
            memory.append([rss_mb(p.pid) for p in procs])     # at the end of the run

        threads = [threading.Thread(target=caller, args=(c,)) for c in range(CALLERS)]
        threads.append(threading.Thread(target=sampler))
        elapsed = run_timed(threads)
        transport.close()
        calls = results["ok"] + results["failed"] + results["lost"]
        first, last = memory[0], memory[-1]
        growth = max(b - a for a, b in zip(first, last))
        return {
            "robots": robots, "seconds": round(elapsed, 1), "calls": calls,
            "calls_s": round(calls / elapsed, 1), "replies_ok": results["ok"],
            "replies_failed": results["failed"], "replies_lost": results["lost"],
            "rtt_ms": summary_ms(latencies),
            "mrtm_rss_mb": {"max": round(max(max(m) for m in memory), 1),
                            "mean_first": round(sum(first) / len(first), 1),
                            "mean_last": round(sum(last) / len(last), 1),
                            "max_growth": round(growth, 1), "samples": len(memory)},
        }
    finally:
        for p in procs:
            p.stop()
