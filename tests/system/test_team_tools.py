"""mrtm-team (list and call), catalogue drift, and a bus full of garbage."""
import subprocess
import time
from pathlib import Path

import pytest

from mrtm.core.errors import CatalogueMismatch

ROOT = Path(__file__).resolve().parents[2]
TEAM = str(ROOT / ".venv/bin/mrtm-team")


def _team(d, *args, timeout=30):
    return subprocess.run([TEAM, "--bus", d.team_bus, "--key", d.key_file, *args],
                          capture_output=True, text=True,
                          timeout=timeout)


def test_mrtm_team_lists_and_calls(deployment):
    d = deployment
    d.cobot("cobot1")
    d.directory()
    d.tank()
    d.watcher.wait_for({"cobot1", "directory", "tank"})
    run = _team(d, "--wait", "0.5")
    assert run.returncode == 0, run.stderr
    rows = {line.split()[0]: line for line in run.stdout.splitlines()[1:]}
    assert set(rows) == {"cobot1", "directory", "tank"}
    assert "companion" in rows["cobot1"] and "available" in rows["cobot1"]
    assert "Elevator-1 (floor 1)" in rows["cobot1"]
    assert "Escort, Navigation, TourGuide" in rows["cobot1"]
    assert "receptionist" in rows["tank"] and rows["tank"].endswith("Speech")
    assert " en,es,fr " in rows["tank"] and " en,es " in rows["cobot1"]    # what each speaks

    got = _team(d, "call", "Directory.people2office", "Manuela Veloso")
    assert got.returncode == 0, got.stderr
    assert got.stdout.strip() == "office: Office-7002\nperson: Manuela Veloso"
    booked = _team(d, "call", "Escort.escort", "room=Office-7412", "now", "now+10m")
    assert booked.returncode == 0, booked.stderr
    assert booked.stdout.startswith("taskId: cobot1:")
    rows = {line.split()[0]: line for line in _team(d).stdout.splitlines()[1:]}
    assert "allocated" in rows["cobot1"]

    bad = _team(d, "call", "Escort.escort", "Office-7412")
    assert bad.returncode == 2 and "missing start, end" in bad.stderr
    failed = _team(d, "call", "Directory.people2office", "Nobody")
    assert failed.returncode == 1
    assert "failed: NotFound (12): No one called 'Nobody' is in the directory." in failed.stderr


def test_a_robot_built_from_another_catalogue_is_reported_and_not_called(deployment):
    d = deployment
    d.processes.start([d.processes.python, ROOT / "tests/helpers/drifted.py",
                       "Directory.people2office", "mrtm.lcmbus.lcm_mrtm",
                       d.config("directory_agent")], ready="mrtm-lcm directory",
                      name="drifted-directory")
    d.tank()
    d.watcher.wait_for({"directory", "tank"})
    run = _team(d, "--wait", "0.5")
    line = next(l for l in run.stdout.splitlines() if l.startswith("directory"))
    assert "DRIFT, not called: Directory.people2office" in line
    from tests_support import tank_client
    transport, tank = tank_client(d)
    try:
        with pytest.raises(CatalogueMismatch, match="Directory.people2office"):
            tank.call("Directory", "people2office", {"personName": "Manuela Veloso"})
    finally:
        transport.close()


def test_garbage_on_the_bus_is_dropped_and_the_team_keeps_working(deployment):
    import lcm
    d = deployment
    d.directory()
    d.cobot("cobot1")
    tank = d.tank()
    d.watcher.wait_for({"directory", "tank", "cobot1"})
    bus = lcm.LCM(d.team_bus)
    captured = []
    bus.subscribe("MRTM_ANNOUNCE", lambda ch, data: captured.append(data))
    while not captured:
        bus.handle_timeout(500)
    from mrtm_lcm import announce_t, directory_people2office_req_t
    req = directory_people2office_req_t()
    req.header.id, req.header.caller, req.header.target = "x-1", "evil", "tank"
    good = req.encode()
    forged = announce_t()
    forged.robot, forged.kind, forged.lease_s = "ghost", "agent", float("nan")
    from mrtm.security.signing import EnvelopeCodec
    wrong_key = EnvelopeCodec(b"k" * 32).seal("MRTM_ANNOUNCE", "evil", b"12345678", 1,
                                             int(time.time() * 1e6), forged.encode())
    junk = [b"", b"\x00" * 3, b"garbage bytes of no type", good[:12], good[:-3],
            good + b"tail", forged.encode(), bytes(range(256)) * 4, wrong_key,
            captured[0][:-1] + bytes([captured[0][-1] ^ 1])]
    for payload in junk:
        for channel in ("MRTM_ANNOUNCE", "MRTM_PROBE", "MRTM_REQ.tank.Directory.people2office",
                        "MRTM_REQ.directory.Directory.people2office", "MRTM_REP.tank.Speech.say",
                        "MRTM_ACK.tank"):
            bus.publish(channel, payload)
    for _ in range(3):
        bus.publish("MRTM_ANNOUNCE", captured[0])          # a replay of a signed announce
    time.sleep(0.5)
    assert tank.alive()
    assert "ghost" not in d.watcher.robots()
    drops = _tank_drops(d)
    assert drops.get("unsigned", 0) >= 40 and drops.get("bad_signature", 0) >= 6
    assert drops.get("replayed", 0) >= 3
    diag = subprocess.run(["rostopic", "echo", "-n", "1", "/cobot1/mrtm/diagnostics"],
                          env=d.roscore.env, capture_output=True, text=True, timeout=30)
    import yaml
    cobot = yaml.safe_load(diag.stdout.split("\n---")[0])
    cobot_drops = dict(zip(cobot["drop_reasons"], cobot["drop_counts"]))
    assert cobot_drops.get("unsigned", 0) >= 8 and cobot_drops.get("replayed", 0) >= 3
    from tests_support import tank_client
    transport, client = tank_client(d)
    try:
        assert client.call("Directory", "people2office", {"personName": "Reid Simmons"}) == \
            {"office": "Office-3001", "person": "Reid Simmons"}
    finally:
        transport.close()
    assert "Traceback" not in tank.output()


def _tank_drops(d) -> dict:
    """Tank's team-bus drop counts, from its diagnostics on its local bus."""
    import lcm
    from mrtm_lcm import diagnostics_t
    bus = lcm.LCM(d.tank_bus)
    got = []
    bus.subscribe("TANK_DIAGNOSTICS", lambda ch, data: got.append(diagnostics_t.decode(data)))
    end = time.monotonic() + 5
    while not got and time.monotonic() < end:
        bus.handle_timeout(200)
    assert got, "no diagnostics from Tank"
    return dict(zip(got[-1].drop_reasons, got[-1].drop_counts))
