"""Faults with several hosts: Tank, cobot1 and cobot2 (and cobot3) each on its own host (a
network namespace on one bridge, mrtm.launch.netns), each CoBot with its own roscore; a
CoBot killed mid-tour, a host cut off and healed, 10% of packets dropped; with three CoBots,
one killed mid-escort and mid-tour (its escort booked again elsewhere, its group re-homed to
one survivor) and another cut off for longer than the exchange lease. Each on an LCM team
bus (multicast across the network), and on Zenoh where the network carries no multicast."""
from __future__ import annotations

import datetime
import json
import os
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

from mrtm.bridge.config import derived_config
from mrtm.security.keys import generate_key
from mrtm.core.errors import MrtmError, NoProvider
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.launch import start_cobot, unique_lcm_url
from mrtm.launch.netns import Network
from mrtm.launch.team import WatcherProcess
from mrtm.zenohbus.team import peer_urls
from tests_support import TWO_GUIDES_CONTENT as CONTENT
from tests_support import TWO_GUIDES_GROUPS as GROUPS
from tests_support import TWO_GUIDES_TOPICS as TOPICS
from tests_support import until as _wait

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = ROOT / ".venv" / "bin"
#: As the one-host system tests: short leases keep the fault tests quick.
TIMING = {"lease_s": 3.0, "announce_period_s": 1.0, "ack_timeout_s": 0.5}
#: The guides' collaboration lease (mrtm.collab.protocol.GuideConfig) and beat.
COLLAB_LEASE_S, COLLAB_BEAT_S = 10.0, 1.0
EVERYONE = sorted(p["id"] for g in GROUPS.values() for p in g)
#: The third guide of the three-CoBot test, its group and topics.
GROUPS3 = {**GROUPS, "cobot3": [{"id": "dana", "name": "Dana", "interests": ["people"],
                                 "answers": {"origin": "Denmark", "city": "Aarhus"}}]}
TOPICS3 = {**TOPICS, "cobot3": ["people", "architecture"]}


class Site:
    """Tank, cobot1 and cobot2 on three hosts of one network. ``transport``: ``lcm`` (one
    ttl=1 multicast team bus) or ``zenoh`` (each host listening on its own address, listing
    the others; the network carries no multicast at all)."""

    def __init__(self, tmp: Path, net: Network, transport: str = "lcm",
                 cobots=("cobot1", "cobot2"), groups=GROUPS, topics=TOPICS):
        self.tmp = tmp
        self.groups, self.topics = groups, topics
        self.net = net
        self.transport = transport
        self.tank_bus = unique_lcm_url(ttl=0)     # Tank's own bus never leaves its host
        self.key_file = tmp / "team.key"
        generate_key(self.key_file)
        self.hosts = {name: net.add_host(name) for name in ("tank", *cobots)}
        if transport == "lcm":
            url = unique_lcm_url(ttl=1)
            self.urls = {name: url for name in self.hosts}
        else:
            net.block_multicast()
            self.urls = peer_urls(self.hosts, {n: h.ip for n, h in self.hosts.items()}, step=0)
        self.cores = {}
        self.procs = {}
        self.watchers = {}
        self._closers = []

    def bus(self, host: str) -> str:
        """The team-bus URL of the processes on ``host``."""
        return self.urls[host]

    def config(self, name: str, robot: str | None = None, host: str | None = None,
               **override) -> Path:
        """A config for a process on ``host`` (default: the robot's own, else Tank's)."""
        host = host or (robot if robot in self.hosts else "tank")
        return derived_config(name, self.tmp, robot, self.tank_bus, **{
            **TIMING, "team_bus": self.bus(host), "team_key_file": str(self.key_file),
            **override})

    def _lcm_process(self, host: str, name: str, argv, ready: str):
        proc = self.hosts[host].popen(argv, self.tmp / "procs" / f"{name}.log", cwd=ROOT,
                                      env=dict(os.environ, PYTHONUNBUFFERED="1"))
        proc.wait_for_output(ready, 20)
        self.procs[name] = proc
        return proc

    def tank(self):
        """Tank's speech, Tank's MRTM and the directory agent, on the tank host."""
        self._lcm_process("tank", "tank-speech", [VENV_BIN / "mrtm-lcm-speech", "--bus",
                          self.tank_bus, "--prefix", "TANK_", "--config", self.config("tank")],
                          "speech speech up")
        self._lcm_process("tank", "tank-mrtm", [sys.executable, ROOT / "tests/helpers/no_ros.py",
                          "mrtm.lcmbus.lcm_mrtm", self.config("tank")], "mrtm-lcm tank")
        self._lcm_process("tank", "directory", [VENV_BIN / "mrtm-lcm",
                          self.config("directory_agent")], "mrtm-lcm directory")

    def cobot(self, robot: str, **args):
        """The CoBot's roscore and ``roslaunch mrtm cobot.launch`` (base, behaviours, MRTM;
        ``guide=True`` and the rest as the launch file's args), on its own host."""
        host = self.hosts[robot]
        core = self.cores[robot] = host.roscore(self.tmp / f"roscore-{robot}")
        proc = host.call(start_cobot, core, robot, self.config("cobot1", robot),
                         log_dir=self.tmp / "nodes", **args)
        host.processes.append(proc)
        self.procs[robot] = proc

    def guide(self, robot: str, time_scale: float = 20.0):
        """A CoBot touring with its group (as test_tour_guides, exchange on proximity)."""
        group = self.tmp / f"{robot}-group.yaml"
        group.write_text(yaml.safe_dump({"participants": self.groups[robot]}))
        topics = yaml.safe_dump(self.topics[robot], default_flow_style=True).strip()
        self.cobot(robot, time_scale=time_scale, start_place="Elevator-7", guide=True,
                   content=CONTENT, group=group, topics=topics, strategy="interests",
                   services=["mrtm/Escort/escort", "tour_guide/report"])

    def watch(self, *hosts: str) -> dict:
        """A passive registry of the team bus on each of ``hosts`` (what that host hears)."""
        for name in hosts:
            host = self.hosts[name]
            w = WatcherProcess(host.popen, self.bus(name), str(self.key_file),
                               self.tmp / "procs" / f"watcher-{name}.log")
            self.watchers[name] = w
            self._closers.append(w.close)
        return self.watchers

    def tank_app(self) -> LocalClient:
        """An app on Tank's local bus (inside the tank host), calling Tank's MRTM."""
        def client():     # LCM opens its receive socket at the first subscribe: in the host
            transport = LcmTransport(self.tank_bus)
            return transport, LocalClient(RpcEndpoint(transport, "test-app", prefix="TANK_"),
                                          "tank")
        transport, app = self.hosts["tank"].call(client)
        self._closers.append(transport.close)
        return app

    def directory_caller(self, host: str, robot: str, n: int):
        """An agent MRTM on ``host`` (a process there) that makes ``n`` directory calls
        once ``go()`` is called; ``result()`` waits for its offices and request count."""
        cfg = self.config("directory_agent", robot, host, kind="agent", providers={})
        go = self.tmp / f"go-{robot}"
        proc = self._lcm_process(host, robot, [sys.executable, ROOT / "tests/helpers/"
                                 "directory_calls.py", cfg, n, go], "ready")

        def result(timeout=240):
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                for line in proc.output().splitlines():
                    if line.startswith("{"):
                        return json.loads(line)
                time.sleep(0.2)
            raise AssertionError(f"{robot} did not finish its calls:\n{proc.output()[-2000:]}")
        return SimpleNamespace(go=go.touch, result=result)

    def receptionist(self, visitors: list[dict]) -> list[dict]:
        """Tank's receptionist, on the tank host, playing scripted visitors."""
        script = self.tmp / "visitors.yaml"
        script.write_text(yaml.safe_dump({"visitors": visitors}))
        run = self.hosts["tank"].run([sys.executable, ROOT / "tests/helpers/no_ros.py",
                                      "mrtm.desk.receptionist", self.config("tank"),
                                      "--script", script], timeout=60,
                                     env=dict(os.environ, PYTHONUNBUFFERED="1"))
        assert run.returncode == 0, run.stdout + run.stderr
        self.transcript = run.stdout
        return [json.loads(line.split(":", 1)[1]) for line in run.stdout.splitlines()
                if line.startswith("OUTCOME:")]

    def rosservice(self, robot: str, service: str, request: str) -> dict:
        run = self.hosts[robot].run(["rosservice", "call", f"/{robot}/{service}", request],
                                    env=self.cores[robot].env)
        assert run.returncode == 0, run.stderr
        return yaml.safe_load(run.stdout)

    def members(self, robot: str) -> list[str]:
        return list(self.rosservice(robot, "tour_guide/report", "participant: ''")["members"])

    def state(self, robot: str) -> dict:
        """The CoBot's latched behaviours/state (its scheduler's bookings)."""
        run = self.hosts[robot].run(["rostopic", "echo", "-n", "1",
                                     f"/{robot}/behaviours/state"], env=self.cores[robot].env)
        assert run.returncode == 0, run.stderr
        return yaml.safe_load(run.stdout.split("\n---")[0])

    def close(self):
        for close in reversed(self._closers):
            close()


@pytest.fixture(params=["lcm", "zenoh"])
def site(request, tmp_path, isolated):
    yield from _site(tmp_path, request.param)


def _site(tmp_path, transport, **kw):
    """A Site on a network of its own, closed with it."""
    net = Network()
    s = None
    try:
        s = Site(tmp_path, net, transport, **kw)
        yield s
    finally:
        try:
            if s is not None:
                s.close()
        finally:
            net.close()


def _gone(watchers: dict, robot: str, since: float, timeout: float) -> dict:
    """Seconds from ``since`` until ``robot`` left each watcher's registry."""
    gone = {}
    while len(gone) < len(watchers):
        now = time.monotonic()
        for name, w in watchers.items():
            if name not in gone and robot not in w.robots():
                gone[name] = now - since
        if now - since > timeout:
            raise AssertionError(f"{robot} still registered on "
                                 f"{sorted(set(watchers) - set(gone))} after {timeout} s")
        time.sleep(0.02)
    return gone


def _groups(site, robots=("cobot1", "cobot2")) -> dict:
    return {r: site.members(r) for r in robots}


def _each_once(groups: dict) -> bool:
    everyone = sorted(p for g in groups.values() for p in g)
    return everyone == EVERYONE


def test_a_cobot_killed_mid_tour_leaves_its_tasks_fail_over_and_its_group_is_rehomed(site):
    site.tank()
    launched = time.monotonic()
    # a quarter speed: still touring at the kill. At real time the tour of 7 items could end
    # before a loaded machine got through the set-up below (seen on a fresh clone: no stop
    # after the second, 15 s after launch, and the check after the set-up found no topic)
    site.guide("cobot1", time_scale=0.25)
    site.guide("cobot2", time_scale=0.25)
    watchers = site.watch("tank", "cobot2")
    for w in watchers.values():
        w.wait_for({"tank", "directory", "cobot1", "cobot2"}, timeout=15)
    app = site.tank_app()
    now = time.time()
    booked = {}
    for i in range(2):     # one escort on each CoBot (the second is taken once one is)
        window = {"room": "Office-7412", "start": now + 3600 + i, "end": now + 4000}
        task = app.call("Escort", "escort", window)["taskId"]
        booked[task.split(":")[0]] = task
        _wait(lambda: not watchers["tank"].robots()[task.split(":")[0]].available, 5,
              "the booked CoBot to announce it is allocated")
    assert set(booked) == {"cobot1", "cobot2"}, booked
    # both guides are touring and know each other's group
    _wait(lambda: site.members("cobot1") and site.members("cobot2"), 20, "both groups")
    time.sleep(2 * COLLAB_BEAT_S)
    before = _groups(site)
    assert _each_once(before), before
    # its group is known from launch; its tour starts once its base answers and its
    # first questions are asked (sentences spoken through Tank)
    try:
        topic = _wait(lambda: site.rosservice("cobot1", "tour_guide/report",
                                              "participant: ''")["topic"], 30, "cobot1 touring")
    except AssertionError as e:     # what the guide did instead (its nodes' own words)
        raise AssertionError(f"{e}; cobot1's launch said:\n"
                             f"{site.procs['cobot1'].output()[-8000:]}") from None
    print("groups before the kill:", before, "cobot1 on topic", repr(topic),
          f"{time.monotonic() - launched:.1f} s after its launch")

    site.procs["cobot1"].kill()                        # a robot losing power mid-tour
    killed = time.monotonic()
    gone = _gone(watchers, "cobot1", killed, TIMING["lease_s"] + 3)
    print("cobot1 left the registries after (s):", gone)
    for name, after in gone.items():
        assert after <= TIMING["lease_s"] + TIMING["announce_period_s"], (name, after)

    # its booking fails with an error naming it; a new booking goes to the survivor
    with pytest.raises(NoProvider, match="cobot1"):
        app.call("Escort", "cancelTask", {"taskId": booked["cobot1"]})
    assert app.call("Escort", "cancelTask", {"taskId": booked["cobot2"]}) == {"status": 0}
    # (cobot2 announces it is free once its scheduler says so, after the cancel's reply)
    _wait(lambda: watchers["tank"].robots()["cobot2"].available, 5, "cobot2 free again")
    again = app.call("Escort", "escort", {"room": "Office-7412", "start": now + 3600,
                                          "end": now + 4000})["taskId"]
    assert again.startswith("cobot2:"), again
    assert site.state("cobot2")["task_ids"] == [again]

    # the survivor re-homes cobot1's group after the collaboration lease, once each
    def rehomed():
        got = site.members("cobot2")
        return got if sorted(got) == EVERYONE else None

    members = _wait(rehomed, COLLAB_LEASE_S + 6, "cobot2 to re-home cobot1's participants")
    print(f"cobot2 guides {members} {time.monotonic() - killed:.1f} s after the kill")
    assert sorted(members) == EVERYONE and len(members) == len(set(members))


@pytest.fixture(params=["lcm", "zenoh"])
def site3(request, tmp_path, isolated):
    """Tank and three touring CoBots, each on its own host."""
    yield from _site(tmp_path, request.param, cobots=("cobot1", "cobot2", "cobot3"),
                     groups=GROUPS3, topics=TOPICS3)


def _node_log(site, robot: str, node: str) -> str:
    """What ``node`` of ``robot`` logged (its ROS log file, with Python logging's lines)."""
    logs = sorted((site.cores[robot].workdir / "ros_home" / "log").glob(f"*/{robot}-{node}-*.log"))
    return "".join(p.read_text(errors="replace") for p in logs)


def _logged_at(line: str) -> float:
    """The Unix time of a ``2026-12-15 06:34:37,733 ...`` log line (this host's local time)."""
    stamp = datetime.datetime.strptime(line[:23], "%Y-%m-%d %H:%M:%S,%f")
    return stamp.timestamp()


def _escorts(site, robots) -> dict:
    """The tasks each CoBot's scheduler holds."""
    return {r: list(site.state(r)["task_ids"]) for r in robots}


def test_three_cobots_a_dead_robots_escort_and_group_move_on_and_a_long_cut_heals(site3):
    site = site3
    robots = ("cobot1", "cobot2", "cobot3")
    everyone = sorted(p["id"] for g in GROUPS3.values() for p in g)
    site.tank()
    for robot in robots:
        site.guide(robot, time_scale=0.5)          # slower than real time: still touring
    watchers = site.watch("tank")
    watchers["tank"].wait_for({"tank", "directory", *robots}, timeout=20)
    _wait(lambda: all(site.members(r) for r in robots), 30, "three groups")
    time.sleep(2 * COLLAB_BEAT_S)
    assert sorted(p for g in _groups(site, robots).values() for p in g) == everyone

    # an escort from now: its CoBot leaves to meet the visitor, and dies on the way
    app = site.tank_app()
    now = time.time()
    first = app.call("Escort", "escort", {"room": "Office-7412", "start": now,
                                          "end": now + 1800})["taskId"]
    dead = first.split(":")[0]
    survivors = tuple(r for r in robots if r != dead)
    assert _escorts(site, (dead,)) == {dead: [first]}
    dead_group = site.members(dead)
    site.procs[dead].kill()
    killed, killed_at = time.monotonic(), time.time()

    # Tank's MRTM books it again on one survivor, once: within a lease plus one call
    def rebooked():
        held = _escorts(site, survivors)
        return held if sum(len(t) for t in held.values()) else None
    held = _wait(rebooked, TIMING["lease_s"] + 10, "the escort booked again")
    (carrier, (again,)), = [(r, t) for r, t in held.items() if t]
    moved, = [line for line in site.procs["tank-mrtm"].output().splitlines()
              if f"booking {first} " in line and f"moved from {dead} to {carrier}" in line]
    rebooked_s = _logged_at(moved) - killed_at
    print(f"{dead} killed mid-escort ({first}); booked again on {carrier} as {again} "
          f"{rebooked_s:.2f} s later")
    assert rebooked_s <= TIMING["lease_s"] + TIMING["announce_period_s"] + 1.0
    # mrtm-team bookings shows the booking with its robot now, and why
    run = site.hosts["tank"].run([VENV_BIN / "mrtm-team", "--bus", site.bus("tank"), "--key",
                                  site.key_file, "--wait", "2", "bookings"], timeout=30)
    print(run.stdout)
    row, = [line.split() for line in run.stdout.splitlines() if line.startswith("tank ")]
    assert row[1] == first and row[2] == "Escort.escort" and row[4] == carrier, row
    assert dead in " ".join(row[6:]), row

    # the dead guide's group is re-homed to exactly one survivor; nobody lost or twice
    def each_once():
        """The survivors' groups once everyone is in exactly one of them, else None."""
        got = _groups(site, survivors)
        return got if sorted(p for g in got.values() for p in g) == everyone else None
    after_kill = _wait(each_once, 1.5 * COLLAB_LEASE_S + 8, f"{dead}'s group re-homed")
    print(f"{dead}'s group {dead_group} re-homed {time.monotonic() - killed:.1f} s after "
          "the kill:", after_kill)
    rehomers = {p: [r for r in survivors
                    if f"re-homes {p} from dead {dead}" in _node_log(site, r, "tour_guide")]
                for p in dead_group}
    print("re-homed by:", rehomers)
    assert all(len(by) == 1 for by in rehomers.values()), rehomers

    # the survivor without the escort is cut off for longer than the exchange lease
    cut = next(r for r in survivors if r != carrier)
    site.hosts[cut].cut()
    cut_at = time.monotonic()
    time.sleep(COLLAB_LEASE_S + 4)
    during = _groups(site, survivors)
    site.hosts[cut].heal()
    healed_at = time.monotonic()
    print(f"groups during the {healed_at - cut_at:.1f} s cut of {cut} (monotonic {cut_at:.2f}-{healed_at:.2f}):", during)
    after_heal = _wait(each_once, COLLAB_LEASE_S + 10, "one group each after the heal")
    time.sleep(2 * COLLAB_BEAT_S)                  # and it stays so
    # the robots never cut off were heard as usual all through the cut: none came near
    # its lease (a publish held up by the unreachable robot would show here)
    gaps = {r: round(watchers["tank"].largest_gap(r, cut_at, healed_at), 2)
            for r in ("tank", "directory", carrier)}
    print(f"longest silence heard on tank's host during the cut ({site.transport}):", gaps)
    assert all(g < TIMING["lease_s"] / 2 for g in gaps.values()), gaps
    settled = _groups(site, survivors)
    print("groups after the heal:", settled)
    assert sorted(p for g in settled.values() for p in g) == everyone, (after_heal, settled)
    # no booking run twice: the escort is on its carrier only, and cancels by its first id
    assert _escorts(site, survivors) == {carrier: [again], cut: []}
    assert app.call("Escort", "cancelTask", {"taskId": first}) == {"status": 0}
    assert _escorts(site, survivors) == {carrier: [], cut: []}


def test_a_host_cut_off_and_healed_loses_and_duplicates_no_one(site):
    site.tank()
    site.guide("cobot1")
    site.guide("cobot2")
    watchers = site.watch("tank", "cobot1", "cobot2")
    everyone = {"tank", "directory", "cobot1", "cobot2"}
    for w in watchers.values():
        w.wait_for(everyone, timeout=15)
    _wait(lambda: site.members("cobot1") and site.members("cobot2"), 20, "both groups")
    time.sleep(2 * COLLAB_BEAT_S)
    assert _each_once(_groups(site))

    # an exchange starts, and cobot2 is cut off in the middle of it
    site.rosservice("cobot1", "tour_guide/exchange", "all: true")
    site.hosts["cobot2"].cut()
    cut_at = time.monotonic()
    lease = TIMING["lease_s"]
    gone = _gone({k: watchers[k] for k in ("tank", "cobot1")}, "cobot2", cut_at, lease + 3)
    gone["cobot2 (losing tank)"] = _gone({"cobot2": watchers["cobot2"]}, "tank", cut_at,
                                         lease + 3)["cobot2"]
    print("expired during the cut after (s):", gone)
    assert all(t <= lease + TIMING["announce_period_s"] for t in gone.values()), gone
    during = _groups(site)
    print("groups during the cut:", during)
    assert _each_once(during), during
    # heal well inside the guides' lease: a cut is not a crash
    time.sleep(max(0.0, COLLAB_LEASE_S - 4 - (time.monotonic() - cut_at)))
    site.hosts["cobot2"].heal()
    healed = time.monotonic()
    for w in watchers.values():
        w.wait_for(everyone, timeout=2 * TIMING["announce_period_s"] + 2)
    print(f"registries converged {time.monotonic() - healed:.2f} s after the heal "
          f"(cut {healed - cut_at:.1f} s)")
    # the exchange finishes or is abandoned; no one is lost or in two groups
    time.sleep(COLLAB_LEASE_S)
    after = _groups(site)
    print("groups after the heal:", after)
    assert _each_once(after), after


def test_ten_percent_loss_every_call_completes_by_retry_and_nothing_is_booked_twice(site):
    site.tank()
    site.cobot("cobot1")
    site.cobot("cobot2")
    watchers = site.watch("tank")
    watchers["tank"].wait_for({"tank", "directory", "cobot1", "cobot2"}, timeout=15)
    caller = site.directory_caller("cobot2", "caller", 100)   # across the network
    app = site.tank_app()
    proto = "udp" if site.transport == "lcm" else "tcp"
    for host in site.hosts.values():
        host.drop(10, proto)

    caller.go()
    calls = caller.result()
    assert calls["offices"] == ["Office-3001"] * 100, calls["offices"]
    requests = calls["requests"]      # one a call, the rest resends

    # 20 bookings, each cancelled but the last two (a booked CoBot takes no other
    # escort, so two can be live at once); a CoBot's "free again" announce may be lost,
    # and then a booking finds no robot free: the app waits an announce period and asks
    # again, at most twice
    now = time.time()
    got, cancelled, errors, busy = [], [], [], 0
    for i in range(20):
        window = {"room": "Office-7412", "start": now + 3600 + 600 * i,
                  "end": now + 3600 + 600 * i + 300}
        task = None
        for attempt in range(3):
            try:
                task = app.call("Escort", "escort", window)["taskId"]
                break
            except NoProvider as exc:
                busy += 1
                if attempt == 2:
                    errors.append(f"escort {i}: {exc}")
                time.sleep(TIMING["announce_period_s"])
            except MrtmError as exc:
                errors.append(f"escort {i}: {type(exc).__name__}: {exc}")
                break
        if task is None:
            continue
        got.append(task)
        if i < 18:
            try:
                assert app.call("Escort", "cancelTask", {"taskId": task}) == {"status": 0}
                cancelled.append(task)
            except MrtmError as exc:
                errors.append(f"cancel {task}: {type(exc).__name__}: {exc}")
    dropped = {name: host.dropped() for name, host in site.hosts.items()}
    for host in site.hosts.values():
        host.drop(0)
    failovers = site.procs["tank-mrtm"].output().count("trying the next provider")
    print("packets dropped per host:", dropped)
    print(f"caller: 100 calls, {requests} requests published "
          f"({requests - 100} resends); Tank MRTM fail-overs: {failovers}; "
          f"bookings asked again after NoProvider: {busy}")
    assert not errors, errors
    assert sum(dropped.values()) > 0
    live = sorted(set(got) - set(cancelled))
    booked = sorted(t for r in ("cobot1", "cobot2") for t in site.state(r)["task_ids"])
    assert booked == live, f"the schedulers hold {booked}, the callers got {live}"


def _site_on_a_network_without_multicast(tmp: Path, transport: str):
    tmp.mkdir(parents=True)
    net = Network()
    try:
        net.block_multicast()
        return Site(tmp, net, transport)
    except BaseException:
        net.close()
        raise


def _close(site):
    try:
        site.close()
    finally:
        site.net.close()


def test_where_the_network_carries_no_multicast_lcm_sees_no_team_and_zenoh_does(
        tmp_path, isolated):
    lcm_site = _site_on_a_network_without_multicast(tmp_path / "lcm", "lcm")
    try:
        lcm_site.tank()
        lcm_site.cobot("cobot1")
        seen = lcm_site.watch("tank", "cobot1")
        seen["tank"].wait_for({"tank", "directory"}, timeout=15)   # its own host: it works
        seen["cobot1"].wait_for({"cobot1"}, timeout=15)
        time.sleep(3 * TIMING["announce_period_s"])
        assert "cobot1" not in seen["tank"].robots() and "tank" not in seen["cobot1"].robots()
    finally:
        _close(lcm_site)

    # the same network, the team bus on Zenoh: the paper's test cases
    site = _site_on_a_network_without_multicast(tmp_path / "zenoh", "zenoh")
    try:
        site.tank()
        for robot in ("cobot1", "cobot2"):       # with the tour guides that take visitors
            site.cobot(robot, guide=True, services=["mrtm/Escort/escort",
                                                    "tour_guide/TourGuide/registerVisitor"])
        site.watch("tank")["tank"].wait_for({"tank", "directory", "cobot1", "cobot2"},
                                            timeout=20)
        bob, alice, ann = site.receptionist([
            {"name": "Bob", "wants": "visit", "person": "Reid Simmons", "escort": False},
            {"name": "Alice", "wants": "visit", "person": "Manuela Veloso", "escort": True},
            {"name": "Ann", "wants": "tour", "interests": ["research"]}])
        # test case 1: the declined escort is cancelled, the accepted one booked
        assert (bob["office"], bob["result"], bob["cancel_status"]) == (
            "Office-3001", "declined", 0), site.transcript
        assert (alice["office"], alice["result"]) == ("Office-7002", "escorted")
        # test case 2: a tour guide booked on the other (free) CoBot, Ann handed to it, and
        # where to meet it
        assert ann["result"] == "tour_booked" and ann["meet"] and ann["visitor"], ann
        assert {alice["robot"], ann["robot"]} == {"cobot1", "cobot2"}
        booked = sorted(t for r in ("cobot1", "cobot2") for t in site.state(r)["task_ids"])
        assert booked == sorted([alice["task"], ann["task"]])
    finally:
        _close(site)
