"""What the Zenoh transport adds to the contract: its URL, channels as keys, a robot's
second process joining through the first, and who it cannot reach."""
import os
import socket
import stat
import struct
import subprocess
import threading
import time
from pathlib import Path

import pytest

from mrtm.core.errors import ConfigError
from mrtm.teambus import channels
from mrtm.wire import codec
from mrtm.teambus.transport import BusError
from mrtm.launch import free_port
from mrtm.zenohbus.linger import address_of, socket_fd
from mrtm.zenohbus.transport import (ZenohOptions, ZenohTransport, key_expr_of, key_of,
                                     parse_url)


def test_the_url_names_listen_and_connect_endpoints():
    opts = parse_url("zenoh:?listen=tcp/0.0.0.0:7447&connect=tcp/10.1.0.2:7447,"
                     "tcp/robot3.lan:7447&scout=multicast&key=team2")
    assert opts == ZenohOptions(("tcp/0.0.0.0:7447",), ("tcp/10.1.0.2:7447",
                                                         "tcp/robot3.lan:7447"), True, "team2")
    assert parse_url("zenoh:") == ZenohOptions()          # scouting is off unless asked
    assert parse_url("zenoh://?connect=tcp/[::1]:7447").connect == ("tcp/[::1]:7447",)
    for bad, problem in [("zenoh:listen=tcp/a:1", "in its query"),
                         ("zenoh:?listen=10.0.0.1:7447", "PROTO/HOST:PORT"),
                         ("zenoh:?connect=ws/10.0.0.1:7447", "PROTO/HOST:PORT"),
                         ("zenoh:?key=a/b", "letters, digits")]:
        with pytest.raises(ConfigError, match=problem):
            parse_url(bad)


def test_channels_are_one_key_chunk_and_patterns_narrow_the_key_expression():
    assert key_of("mrtm", "MRTM_REQ.cobot1.Escort.escort") == "mrtm/MRTM_REQ.cobot1.Escort.escort"
    for bad in ("", "A/B", "A*", "A$B", "A?", "A#", "A B"):
        with pytest.raises(BusError, match="cannot travel on Zenoh"):
            key_of("mrtm", bad)
    assert key_expr_of("mrtm", channels.ANNOUNCE) == "mrtm/MRTM_ANNOUNCE"
    assert key_expr_of("mrtm", channels.exactly(channels.collab("cobot1"))) == \
        "mrtm/MRTM_COLLAB.cobot1"
    assert key_expr_of("mrtm", channels.requests_to("MRTM_", "cobot1")) == \
        "mrtm/MRTM_REQ.cobot1.$*"
    assert key_expr_of("mrtm", channels.replies_to("MRTM_", "tank")) == "mrtm/MRTM_REP.tank.$*"
    assert key_expr_of("mrtm", ".*") == "mrtm/*"


@pytest.fixture
def opened():
    made = []

    def make(url):
        t = ZenohTransport(url)
        made.append(t)
        return t
    yield make
    for t in made:
        t.close()


def _hears(sender, receiver, timeout=10.0) -> bool:
    got = threading.Event()
    receiver.subscribe("PING", lambda ch, d: got.set())
    end = time.monotonic() + timeout
    while time.monotonic() < end and not got.is_set():
        sender.publish("PING", b"")
        got.wait(0.05)
    return got.is_set()


def test_a_robots_second_process_joins_through_the_first(isolated, opened):
    port = free_port()
    # (on one host with only loopback: 0.0.0.0 would advertise no address to gossip)
    url = f"zenoh:?listen=tcp/127.0.0.1:{port}"
    mrtm = opened(url)
    guide = opened(url)                       # the same config: its port is taken
    assert mrtm.listening == (f"tcp/127.0.0.1:{port}",)
    assert guide.listening[0].startswith("tcp/127.0.0.1:") and guide.listening != mrtm.listening
    other = opened(f"zenoh:?connect=tcp/127.0.0.1:{port}")   # another robot
    assert _hears(guide, mrtm) and _hears(mrtm, guide)
    assert _hears(guide, other) and _hears(other, guide)


def test_an_unreachable_peer_is_retried_and_reported_missing(isolated, opened):
    port = free_port()
    t0 = time.monotonic()
    lonely = opened(f"zenoh:?connect=tcp/127.0.0.1:{port}")
    assert time.monotonic() - t0 < 5           # starts without it
    assert lonely.missing() == [f"tcp/127.0.0.1:{port}"]
    peer = opened(f"zenoh:?listen=tcp/127.0.0.1:{port}")     # comes up later
    assert _hears(peer, lonely)
    assert lonely.missing() == []


MRTM_TEAM = Path(__file__).resolve().parents[2] / ".venv" / "bin" / "mrtm-team"


def test_mrtm_team_lists_the_peers_it_cannot_reach(isolated):
    port = free_port()
    run = subprocess.run([MRTM_TEAM, "--bus", f"zenoh:?connect=tcp/127.0.0.1:{port}",
                          "--wait", "1"], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
    assert f"NOT REACHED  tcp/127.0.0.1:{port}" in run.stdout


def test_the_mirror_puts_the_zenoh_team_bus_on_lcm_for_lcm_spy(isolated, opened, lcm_url):
    import lcm
    port = free_port()
    robot = opened(f"zenoh:?listen=tcp/127.0.0.1:{port}")
    mirror = subprocess.Popen([MRTM_TEAM, "--bus", f"zenoh:?connect=tcp/127.0.0.1:{port}",
                               "mirror", lcm_url, "--seconds", "20"], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert "mirroring" in mirror.stdout.readline()
        got = []
        spy = lcm.LCM(lcm_url)
        spy.subscribe("MRTM_.*", lambda ch, data: got.append((ch, data)))
        data = codec.encode_probe("cobot7", 1)
        end = time.monotonic() + 10
        while not got and time.monotonic() < end:
            robot.publish(channels.PROBE, data)
            spy.handle_timeout(100)
        assert got and got[0] == (channels.PROBE, data)     # the bytes as they travel
        spy.publish(channels.ANNOUNCE, b"from lcm")          # one way: nothing goes back
        heard = []
        robot.subscribe(channels.ANNOUNCE, lambda ch, d: heard.append(d))
        time.sleep(0.5)
        assert heard == []
    finally:
        mirror.terminate()
        mirror.wait(10)


def test_every_link_socket_is_set_not_to_linger(isolated, opened):
    """Zenoh lingers 10 s on closing a TCP link (mrtm.zenohbus.linger): ours do not."""
    port = free_port()
    one = opened(f"zenoh:?listen=tcp/127.0.0.1:{port}")
    two = opened(f"zenoh:?connect=tcp/127.0.0.1:{port}")
    assert _hears(one, two) and _hears(two, one)
    for transport in (one, two):
        links = list(transport._session.info.links())
        assert links and transport.unlingered == len(links)
        for link in links:
            fd = socket_fd(str(link.src), str(link.dst))
            assert fd is not None, link
            with socket.socket(fileno=os.dup(fd)) as dup:
                onoff, _ = struct.unpack("ii", dup.getsockopt(socket.SOL_SOCKET,
                                                              socket.SO_LINGER, 8))
            assert onoff == 0, (str(link.src), str(link.dst))
    assert address_of("udp/10.0.0.1:7447") is None            # only TCP streams linger
    assert address_of("tls/[::ffff:10.0.0.1]:7447") == ("10.0.0.1", 7447)


def test_an_oversized_message_is_dropped_before_it_is_queued_and_the_queue_is_bounded(
        isolated, opened):
    from mrtm.teambus.transport import MAX_MESSAGE_BYTES, RECEIVE_QUEUE
    port = free_port()
    rx = opened(f"zenoh:?listen=tcp/127.0.0.1:{port}")
    tx = opened(f"zenoh:?connect=tcp/127.0.0.1:{port}")
    assert _hears(tx, rx)
    heard, release = [], threading.Event()
    rx.subscribe("BIG", lambda ch, d: heard.append(len(d)))
    time.sleep(0.3)
    tx.publish("BIG", bytes(MAX_MESSAGE_BYTES + 1))
    tx.publish("BIG", bytes(MAX_MESSAGE_BYTES))
    end = time.monotonic() + 5
    while not heard and time.monotonic() < end:
        time.sleep(0.02)
    assert heard == [MAX_MESSAGE_BYTES] and rx.counters.snapshot()["dropped"]["oversized"] == 1
    # a handler that does not keep up: the queue holds RECEIVE_QUEUE, the rest is counted
    rx.subscribe("SLOW", lambda ch, d: release.wait(30))
    time.sleep(0.3)
    for i in range(3 * RECEIVE_QUEUE):          # paced: the sender's own queue keeps up
        tx.publish("SLOW", b"x")
        if i % 100 == 99:
            time.sleep(0.005)
    end = time.monotonic() + 10
    while not rx.counters.snapshot()["dropped"].get("queue_full") and time.monotonic() < end:
        time.sleep(0.05)
    release.set()
    assert rx.counters.snapshot()["dropped"]["queue_full"] > 0
    assert rx._inbox.qsize() <= RECEIVE_QUEUE


def test_over_tls_only_a_peer_with_the_teams_certificate_is_linked(isolated, opened,
                                                                    tmp_path):
    from mrtm.core.errors import ConfigError
    from mrtm.tools.keygen import main as keygen
    assert keygen(["tls", str(tmp_path / "tls"), "--member", "cobot1:127.0.0.1",
                   "--member", "cobot2:127.0.0.1"]) == 0
    assert keygen(["tls", str(tmp_path / "other"), "--member", "mallory:127.0.0.1"]) == 0
    assert stat.S_IMODE((tmp_path / "tls/cobot1/robot.key").stat().st_mode) == 0o600
    port = free_port()
    one = opened(f"zenoh:?listen=tls/127.0.0.1:{port}&tls={tmp_path}/tls/cobot1")
    two = opened(f"zenoh:?connect=tls/127.0.0.1:{port}&tls={tmp_path}/tls/cobot2")
    assert _hears(one, two) and _hears(two, one)
    assert all(str(link.dst).startswith("tls/") or str(link.src).startswith("tls/")
               for link in one._session.info.links())
    # a peer of another CA, or with none, is never linked
    mallory = opened(f"zenoh:?connect=tls/127.0.0.1:{port}&tls={tmp_path}/other/mallory")
    assert not _hears(mallory, one, timeout=3.0)
    with pytest.raises(ConfigError, match="every endpoint is tls/HOST:PORT"):
        opened(f"zenoh:?connect=tcp/127.0.0.1:{port}&tls={tmp_path}/tls/cobot2")
    with pytest.raises(ConfigError, match="no ca.pem, robot.pem, robot.key there"):
        opened(f"zenoh:?connect=tls/127.0.0.1:{port}&tls={tmp_path}")
    # in a bridge config the folder is relative to the config's, as its key files are
    from mrtm.bridge.config import load_config
    (tmp_path / "cobot2.yaml").write_text(
        f"robot: cobot2\nkind: companion\nteam_bus: 'zenoh:?connect=tls/127.0.0.1:{port}"
        "&tls=tls/cobot2'\n")
    assert load_config(tmp_path / "cobot2.yaml").team_bus.endswith(f"tls={tmp_path}/tls/cobot2")
