"""On Zenoh, one robot cut off, or on a slow link, must not make the others go unheard.

Three robot stand-ins (tests/helpers/zenoh_beats.py), each on a host of its own (network
namespaces, no multicast), beat every 0.1 s and send a guide's worth of other traffic. One
is cut off for longer than Zenoh's link lease, or held to 20 kbit/s; the other two must
keep hearing each other as before. Before the fixes in mrtm.zenohbus (sockets that do not
linger, puts that drop rather than block) the cut silenced both for 3-10 s, starting when
Zenoh dropped its links to the cut robot, and the slow link held a publisher 1.1 s."""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mrtm.launch.netns import Network
from mrtm.zenohbus.team import peer_urls
from mrtm.zenohbus.transport import CONNECT_RETRY_MAX_MS, LINK_LEASE_MS

HELPER = Path(__file__).resolve().parents[1] / "helpers" / "zenoh_beats.py"
#: Zenoh's link lease (transport/link/tx/lease, as the team bus sets it): past it, links
#: are dropped.
ZENOH_LINK_LEASE_S = LINK_LEASE_MS / 1000
#: Other traffic of each stand-in, bytes a second (a busy guide: statuses, exchanges).
BULK_B_S = 50_000
#: The longest two live robots may go unheard: a third of the tests' 3 s MRTM lease.
LONGEST_SILENCE_S = 1.0


def _here(argv, check=True):
    """``argv`` in the test's own namespace, where the network's bridge is."""
    return subprocess.run(argv, check=check, capture_output=True, text=True, timeout=30)


def _heard(proc) -> dict[str, list[float]]:
    """Sender -> the monotonic times its beats reached ``proc``."""
    heard: dict[str, list[float]] = {}
    text = proc.output()
    for line in text[:text.rfind("\n") + 1].splitlines():        # whole lines only
        if line.startswith("{"):
            beat = json.loads(line)
            heard.setdefault(beat["from"], []).append(beat["at"])
    return heard


def _longest_silence(times: list[float], start: float, end: float) -> float:
    inside = [t for t in times if start <= t <= end]
    points = [start, *inside, end]
    return max(b - a for a, b in zip(points, points[1:]))


def _wait_heard(procs, senders, since: float, timeout: float) -> float:
    """Seconds after ``since`` until every proc has heard every sender after ``since``."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if all(any(t > since for t in _heard(p).get(s, ())) for p in procs for s in senders):
            return time.monotonic() - since
        time.sleep(0.1)
    raise AssertionError(f"{senders} not heard by every robot within {timeout} s")


@pytest.mark.parametrize("fault", ["cut", "slow"])
def test_one_robot_cut_off_or_slow_leaves_the_others_heard(fault, tmp_path, isolated):
    with Network() as net:
        net.block_multicast()
        hosts = {name: net.add_host(name) for name in ("a", "b", "c")}
        urls = peer_urls(hosts, {n: h.ip for n, h in hosts.items()}, step=0)
        procs = {n: h.popen([sys.executable, HELPER, n, urls[n], BULK_B_S],
                            tmp_path / f"{n}.log") for n, h in hosts.items()}
        for proc in procs.values():
            proc.wait_for_output("ready", 20)
        _wait_heard(procs.values(), hosts, time.monotonic(), 20)
        time.sleep(1)
        c = hosts["c"]
        start = time.monotonic()
        if fault == "cut":
            c.cut()
        else:       # both ways: c's own link, and the bridge's port toward c
            for run, dev in ((c.run, "eth0"), (_here, c.port)):
                run(["tc", "qdisc", "add", "dev", dev, "root", "tbf", "rate", "20kbit",
                     "burst", "1600", "latency", "50ms"], check=True)
        time.sleep(ZENOH_LINK_LEASE_S + 3)      # past the lease: Zenoh drops c's links
        end = time.monotonic()
        if fault == "cut":
            c.heal()
        else:
            for run, dev in ((c.run, "eth0"), (_here, c.port)):
                run(["tc", "qdisc", "del", "dev", dev, "root"], check=True)
        back = _wait_heard([procs["a"], procs["b"]], ["c"], end, 10)
        silences = {f"{s} at {r}": round(_longest_silence(_heard(procs[r])[s], start, end), 2)
                    for r in "ab" for s in "ab"}
        print(f"{fault} of c for {end - start:.1f} s: longest silences {silences}; "
              f"c heard again {back:.2f} s after")
        assert all(v < LONGEST_SILENCE_S for v in silences.values()), silences


def test_a_lost_link_between_two_robots_guides_comes_back(tmp_path, isolated):
    """Each robot runs two processes (its MRTM, its guide: the second listens on the next
    port). Only the link between two guides is lost, for longer than Zenoh's lease, while
    every other link stays up. Zenoh makes a link it found by gossip again only when a new
    link brings news of it, and here none does: before each process connected to every
    robot's two ports, the guides never heard each other again (25 s watched)."""
    with Network() as net:
        net.block_multicast()
        hosts = {name: net.add_host(name) for name in ("a", "c")}
        urls = peer_urls(hosts, {n: h.ip for n, h in hosts.items()}, step=0)
        procs = {}
        for n, h in hosts.items():
            for role in ("mrtm", "guide"):          # in order: the guide takes the next port
                procs[n + role] = h.popen([sys.executable, HELPER, n + role, urls[n], 1000],
                                          tmp_path / f"{n}{role}.log")
                procs[n + role].wait_for_output("ready", 20)
        _wait_heard(procs.values(), procs, time.monotonic(), 20)
        guide_port = int(urls["c"].split("&")[0].rsplit(":", 1)[1]) + 1
        rule = ["-p", "tcp", "-m", "multiport", "--ports", str(guide_port), "-j", "DROP"]
        c = hosts["c"]
        for chain in ("INPUT", "OUTPUT"):     # c's guide's own listener: its link to a's guide
            c.run(["iptables", "-A", chain, *rule], check=True)
        time.sleep(ZENOH_LINK_LEASE_S + 3)
        for chain in ("INPUT", "OUTPUT"):
            c.run(["iptables", "-D", chain, *rule], check=True)
        healed = time.monotonic()
        back = _wait_heard([procs["aguide"]], ["cguide"], healed, 5)
        print(f"a's guide hears c's guide {back:.2f} s after the link could come back")


def test_a_robot_is_heard_again_soon_after_a_cut_heals(tmp_path, isolated):
    """A link that outlives a cut is not used again before its lease runs out: with Zenoh's
    10 s lease, c was heard again 10.1 s after a cut began however early it healed (3.1 s
    after a 7 s cut, 2.1 s after 8 s, 1.1 s after 9 s). A link closed in the cut (the team
    bus's 3 s lease) is opened again on the next connect retry, at most
    CONNECT_RETRY_MAX_MS later (0.1-0.7 s measured)."""
    with Network() as net:
        net.block_multicast()
        hosts = {name: net.add_host(name) for name in ("a", "c")}
        urls = peer_urls(hosts, {n: h.ip for n, h in hosts.items()}, step=0)
        procs = {n: h.popen([sys.executable, HELPER, n, urls[n], 1000], tmp_path / f"{n}.log")
                 for n, h in hosts.items()}
        for proc in procs.values():
            proc.wait_for_output("ready", 20)
        _wait_heard(procs.values(), hosts, time.monotonic(), 20)
        hosts["c"].cut()
        time.sleep(7.0)
        hosts["c"].heal()
        healed = time.monotonic()
        back = _wait_heard([procs["a"]], ["c"], healed, 15)
        print(f"c heard again {back:.2f} s after the heal")
        assert back < CONNECT_RETRY_MAX_MS / 1000 + 0.8, back      # 2.8 s
