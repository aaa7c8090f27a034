"""One team across two transports: Tank, the directory and cobot1 on a multicast LAN (LCM),
cobot2 reached over Zenoh, joined by one `mrtm-team relay` process. Calls cross both ways,
every message arrives once on each side, and signatures and replay windows hold end to
end (the relay carries the messages unchanged and holds no key)."""
import collections
import subprocess
import time
from pathlib import Path

import lcm

from mrtm.security.keys import load_key
from mrtm.security.signing import EnvelopeCodec
from mrtm.launch import free_port
from mrtm.launch.team import TeamWatcher
from tests_support import tank_client

VENV_BIN = Path(__file__).resolve().parents[2] / ".venv" / "bin"


def _envelopes(path: Path, key, until: float = float("inf")) -> collections.Counter:
    """(channel, sender, boot, sequence) of every team-bus message in an LCM log, logged
    before ``until`` (Unix time)."""
    opener = EnvelopeCodec(key)
    seen = collections.Counter()
    for e in lcm.EventLog(str(path), "r"):
        if e.channel.startswith("MRTM_") and e.timestamp / 1e6 < until:
            env = opener.open(e.channel, e.data)
            seen[(e.channel, env.sender, env.boot, env.seq)] += 1
    return seen


def test_an_lcm_lan_and_a_zenoh_robot_are_one_team_through_a_relay(deployment, processes):
    d = deployment
    port = free_port()
    relay_url = f"zenoh:?listen=tcp/127.0.0.1:{port}"
    remote_url = f"zenoh:?listen=tcp/127.0.0.1:{port + 10}&connect=tcp/127.0.0.1:{port}"
    lan_log, remote_log = d.tmp / "lan.lcmlog", d.tmp / "remote.lcmlog"
    logger = processes.start([VENV_BIN / "lcm-logger", f"--lcm-url={d.team_bus}", "-q",
                              lan_log], name="lcm-logger")
    relay = processes.start([VENV_BIN / "mrtm-team", "--bus", d.team_bus, "relay", relay_url],
                            ready="relaying", name="relay")
    recorder = processes.start([VENV_BIN / "mrtm-team", "--bus",
                                f"zenoh:?listen=tcp/127.0.0.1:{port + 20}&connect="
                                f"tcp/127.0.0.1:{port}", "record", remote_log],
                               ready="recording", name="recorder")
    d.directory()
    d.tank()
    d.cobot("cobot1")
    core2 = d.own_roscore()
    d.cobot("cobot2", core=core2, team_bus=remote_url)
    d.watcher.wait_for({"tank", "directory", "cobot1", "cobot2"}, timeout=20)
    remote = TeamWatcher(f"zenoh:?listen=tcp/127.0.0.1:{port + 30}&connect="
                         f"tcp/127.0.0.1:{port}", str(d.key_file))
    try:
        remote.wait_for({"tank", "directory", "cobot1", "cobot2"}, timeout=20)
    finally:
        remote.close()

    transport, app = tank_client(d)
    try:
        now = time.time()
        window = {"room": "Office-7412", "start": now + 3600, "end": now + 4000}
        first = app.call("Escort", "escort", window)["taskId"]
        # cobot1 (the lower id) is booked and says so: the next booking crosses the relay
        deadline = time.monotonic() + 5
        while d.watcher.robots()["cobot1"].available and time.monotonic() < deadline:
            time.sleep(0.05)
        second = app.call("Escort", "escort", window)["taskId"]
        assert first.startswith("cobot1:") and second.startswith("cobot2:"), (first, second)
        assert d.state("cobot2", core2)["task_ids"] == [second]
        assert app.call("Escort", "cancelTask", {"taskId": second}) == {"status": 0}
        assert d.state("cobot2", core2)["task_ids"] == []
    finally:
        transport.close()
    # and the other way: cobot2 (on Zenoh) has Tank (on LCM) speak
    run = subprocess.run(["rosservice", "call", "/cobot2/mrtm/Speech/say",
                          "message: 'hello from across the relay'"], env=core2.env,
                         capture_output=True, text=True, timeout=30)
    assert run.returncode == 0 and "success: True" in run.stdout, run.stdout + run.stderr
    d.speech.wait_for_output("hello from across the relay", 5)

    time.sleep(1.0)
    stopped = time.time()          # what was said in the last second may still be on its way
    for proc in (recorder, logger, relay):
        proc.stop()
    key = load_key(d.key_file)
    lan, far = _envelopes(lan_log, key), _envelopes(remote_log, key)
    assert lan and far
    assert max(lan.values()) == 1 and max(far.values()) == 1, "a message carried twice"
    # everything cobot2 said reached the LAN, and everything Tank said reached cobot2's side
    from_cobot2 = {k for k in far if k[1] == "cobot2"}
    from_tank = {k for k in _envelopes(lan_log, key, stopped - 1.0) if k[1] == "tank"}
    started = min(k[3] for k in from_tank if k in far)      # once the relay was up
    assert from_cobot2 <= set(lan)
    assert {k for k in from_tank if k[3] >= started} <= set(far)
    assert "relaying between" in relay.output() and "echoes" in relay.output()
