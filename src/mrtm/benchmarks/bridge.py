"""The ``bridge`` part of results/bench.json: a CoBot (roscore, behaviours, a directory
node, its MRTM) and Tank (LCM MRTM, speech) as real processes on an isolated team bus.

* direct_ros_rtt_ms: rospy client (persistent connection) -> the CoBot's own Directory
  service, the baseline; direct_ros_default_proxy_rtt_ms: the same with rospy's default
  proxy, a new connection per call;
* tank_to_cobot_rtt_ms: an app on Tank's local bus -> Tank MRTM -> team bus -> CoBot MRTM
  -> the same service; cobot_to_tank_rtt_ms: rospy client sealing the sentence (as the tour
  guide does) -> CoBot MRTM Speech.say -> team bus -> Tank MRTM -> Tank's speech, which
  opens it;
* lcm_round_trip_ms: one bare LCM request/reply between two Python processes
  (``lcm_floor``); bridged_floor_ms = direct + 2 of them (Tank's app <-> its MRTM, Tank
  <-> CoBot MRTM), the least the bridged path can cost however lean the MRTMs are;
* throughput with 8 concurrent callers; RSS of each MRTM once the replies of that load
  have left its caches; idle team-bus bytes per robot (the team's messages, as on the bus,
  signatures included; Zenoh's own keep-alives are not counted).

``run(security="per_robot")``: each robot signs as itself (Ed25519, under a roster) instead
of the team key's HMAC (``security_modes`` in results/bench.json).
``run("zenoh")`` is the same with the team bus on Zenoh (Tank's local bus and ROS stay as
they are), and ``zenoh_round_trip_ms``, a bare Zenoh round trip (``zenoh_floor``), instead
of the LCM one.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import yaml

from mrtm.benchmarks import hops, lcm_floor, zenoh_floor
from mrtm.benchmarks.stats import rss_mb, run_timed, summary_ms
from mrtm.security.keys import generate_key
from mrtm.security.identity import make_team
from mrtm.bridge.config import derived_config
from mrtm.bridge.rpc import REPLY_TTL_S, RpcEndpoint
from mrtm.core import trace
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport
from mrtm.launch import ManagedProcess, Roscore, start_node, unique_lcm_url
from mrtm.launch.team import TeamWatcher
from mrtm.teambus import channels
from mrtm.teambus.transports import open_transport
from mrtm.zenohbus.team import peer_urls

__all__ = ["run"]

#: The bench's marks by the STEPS kinds of mrtm.benchmarks.hops.
TRACE_NAMES = {"bench@TANK_": "app@TANK_", "tank@TANK_": "mrtm@TANK_",
               "tank@team-bus": "mrtm@team-bus", "cobot1@team-bus": "peer@team-bus"}

N_CALLS = 1000
CALLERS = 8
LOAD_S = 5.0
IDLE_S = 10.0


#: The bench's team under a roster: who may provide what.
MEMBERS = {"tank": ("receptionist", ("Speech",)),
           "cobot1": ("companion", ("Directory", "Escort", "Navigation", "TourGuide")),
           "bench": ("operator", ())}


def _config(tmp: Path, name: str, team: str, local: str | None, per_robot: bool) -> Path:
    extra = {"identity_file": str(tmp / f"{name}.id"),
             "roster_file": str(tmp / "roster.json")} if per_robot else {}
    return derived_config(name, tmp, local_bus=local, team_bus=team,
                          team_key_file=str(tmp / "team.key"), **extra)


def _ros_client(core, service, qualname, n, *args, persistent=True, seal=None) -> list[float]:
    env = dict(core.env, MRTM_BENCH_PERSISTENT=str(int(persistent)))
    if seal:
        env["MRTM_BENCH_SEAL_CONFIG"] = str(seal)
    out = subprocess.run([sys.executable, "-m", "mrtm.benchmarks.ros_client", service, qualname,
                          str(n), *args], env=env, capture_output=True, text=True, timeout=300)
    if out.returncode:
        raise RuntimeError(f"the timing client of {service} failed: {out.stderr.strip()[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def _timed_calls(client, n) -> list[float]:
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        client.call("Directory", "people2office", {"personName": "Manuela Veloso"})
        samples.append(time.perf_counter() - t0)
    return samples


def _throughput(tank_bus: str, seconds: float) -> float:
    transport = LcmTransport(tank_bus)
    clients = [LocalClient(RpcEndpoint(transport, f"load{i}", prefix=channels.TANK_PREFIX), "tank")
               for i in range(CALLERS)]
    counts = [0] * CALLERS
    stop = time.monotonic() + seconds

    def caller(i):
        while time.monotonic() < stop:
            clients[i].call("Directory", "people2office", {"personName": "Reid Simmons"})
            counts[i] += 1

    elapsed = run_timed([threading.Thread(target=caller, args=(i,)) for i in range(CALLERS)])
    transport.close()
    return round(sum(counts) / elapsed, 1)


def _idle_bytes_per_robot(team_bus: str, robots: int, seconds: float) -> float:
    transport = open_transport(team_bus)
    seen = {"bytes": 0}

    def count(channel, data):
        seen["bytes"] += len(data) + len(channel)

    transport.subscribe(".*", count)
    time.sleep(seconds)
    transport.close()
    return round(seen["bytes"] / seconds / robots, 1)


def run(team_transport: str = "lcm", n_calls: int = N_CALLS,
        security: str = "team_hmac") -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="mrtm-bench-"))
    per_robot = security == "per_robot"
    tank_bus = unique_lcm_url()
    if team_transport == "lcm":
        team = unique_lcm_url()
        urls = {name: team for name in ("tank", "cobot1", "bench")}
    else:
        urls = peer_urls(["tank", "cobot1", "bench"])
    if per_robot:
        make_team(tmp, MEMBERS, "bench")
    else:
        generate_key(tmp / "team.key")
    core = Roscore(tmp).start()
    traces = tmp / "trace"                # every process marks its hops (mrtm.core.trace)
    traces.mkdir()
    traced = {trace.ENV: str(traces)}
    procs = []
    try:
        procs.append(start_node(core, "behaviours", namespace="/cobot1",
                                services=["behaviours/Escort/escort"], log_dir=tmp))
        procs.append(start_node(core, "directory", namespace="/cobot1",
                                services=["behaviours/Directory/people2office"], log_dir=tmp,
                                env=traced))
        cobot_cfg = _config(tmp, "cobot1", urls["cobot1"], None, per_robot)
        data = yaml.safe_load(cobot_cfg.read_text())
        data["providers"]["Directory"] = {"ros": "behaviours"}
        cobot_cfg.write_text(yaml.safe_dump(data))
        cobot = start_node(core, "cobot_mrtm", str(cobot_cfg), namespace="/cobot1",
                           services=["mrtm/Directory/people2office"], log_dir=tmp, env=traced)
        procs.append(cobot)
        bin_dir = Path(sys.executable).parent
        tank_cfg = _config(tmp, "tank", urls["tank"], tank_bus, per_robot)
        speech = ManagedProcess([bin_dir / "mrtm-lcm-speech", "--bus", tank_bus, "--prefix",
                                 channels.TANK_PREFIX, "--config", tank_cfg],
                                tmp / "speech.log").start()
        tank = ManagedProcess([bin_dir / "mrtm-lcm", tank_cfg], tmp / "tank.log",
                              env=dict(os.environ, **traced)).start()
        procs += [speech, tank]
        speech.wait_for_output("up on", 15)
        tank.wait_for_output("mrtm-lcm tank", 15)
        watcher = TeamWatcher(urls["bench"], str(tmp / "team.key"), **({
            "identity_file": str(tmp / "bench.id"), "roster_file": str(tmp / "roster.json")}
            if per_robot else {}))
        watcher.wait_for({"cobot1", "tank"})
        watcher.close()
        time.sleep(0.5)

        direct = _ros_client(core, "/cobot1/behaviours/Directory/people2office",
                             "Directory.people2office", n_calls, "personName=Manuela Veloso")
        direct_default = _ros_client(core, "/cobot1/behaviours/Directory/people2office",
                                     "Directory.people2office", n_calls // 2,
                                     "personName=Manuela Veloso", persistent=False)
        transport = LcmTransport(tank_bus)
        client = LocalClient(RpcEndpoint(transport, "bench", prefix=channels.TANK_PREFIX), "tank")
        _timed_calls(client, 20)
        trace.start(traces)                    # the app's own marks: the bridged calls only
        bridged = _timed_calls(client, n_calls)
        trace.write()
        trace.stop()
        transport.close()
        floor_rtt = (lcm_floor.round_trips(unique_lcm_url(), n_calls) if team_transport == "lcm"
                     else zenoh_floor.round_trips(n_calls))
        # sealed by the caller, as the tour guide seals what it says; opened by Tank's speech
        reverse = _ros_client(core, "/cobot1/mrtm/Speech/say", "Speech.say", n_calls // 2,
                              "message=bench", "language=en", seal=cobot_cfg)
        throughput = _throughput(tank_bus, LOAD_S)
        time.sleep(REPLY_TTL_S + 2.0)    # the replies of the burst leave the caches
        rss = {"tank": round(rss_mb(tank.pid), 1), "cobot": round(rss_mb(cobot.pid), 1)}
        idle = _idle_bytes_per_robot(urls["bench"], 2, IDLE_S)
        direct_ms, bridged_ms, floor_ms = (summary_ms(x) for x in (direct, bridged, floor_rtt))
        # the floor: direct, Tank's app <-> its MRTM on LCM, Tank <-> CoBot on the team bus
        lcm_p50 = floor_ms["p50"] if team_transport == "lcm" else summary_ms(
            lcm_floor.round_trips(unique_lcm_url(), n_calls))["p50"]
        floor_p50 = direct_ms["p50"] + lcm_p50 + floor_ms["p50"]
        result = {
            "direct_ros_rtt_ms": direct_ms,
            # rospy's default ServiceProxy (a new connection per call), for context
            "direct_ros_default_proxy_rtt_ms": summary_ms(direct_default),
            "tank_to_cobot_rtt_ms": bridged_ms,
            "cobot_to_tank_rtt_ms": summary_ms(reverse),
            "throughput_calls_s": throughput, "concurrent_callers": CALLERS,
            "mrtm_rss_mb": rss,
            "idle_bus_bytes_s_per_robot": idle,
            "bridged_over_direct_p50": round(bridged_ms["p50"] / direct_ms["p50"], 2),
            f"{team_transport}_round_trip_ms": floor_ms,
            "bridged_floor_ms": round(floor_p50, 3),
            "floor_over_direct_p50": round(floor_p50 / direct_ms["p50"], 2),
        }
    finally:
        for p in reversed(procs):
            p.stop()
        core.stop()
    # the processes wrote their marks as they exited
    result["breakdown"] = hops.breakdown(trace.read(traces), "bench@TANK_", TRACE_NAMES)
    return result
