"""MRTM end to end: ROS CoBots, the LCM Tank and a directory agent as real processes on an
isolated team bus (paper §6.1, test case 1 (case 2: test_tour_handover.py), and what a bridge
must survive)."""
import subprocess
from pathlib import Path
import time

import lcm
import pytest

from mrtm.core.errors import NoProvider
from mrtm.security.keys import load_key
from mrtm.security.signing import EnvelopeCodec
from mrtm.teambus import channels
from mrtm.wire import codec
from mrtm.wire.collab_codec import decode_bookings

VENV_BIN = Path(__file__).resolve().parents[2] / ".venv" / "bin"


from tests_support import tank_client as _tank_client


def test_case_1_escort_declined_then_accepted(deployment, processes):
    d = deployment
    log = d.tmp / "team_bus.lcmlog"
    logger = processes.start([VENV_BIN / "lcm-logger", f"--lcm-url={d.team_bus}", "-q", log],
                             name="lcm-logger")
    d.cobot("cobot1")
    d.directory()
    d.tank()
    d.watcher.wait_for({"cobot1", "directory", "tank"})
    outcomes = d.receptionist([
        {"name": "Bob", "wants": "visit", "person": "Reid Simmons", "escort": False},
        {"name": "Alice", "wants": "visit", "person": "Manuela Veloso", "escort": True},
    ])
    bob, alice = outcomes
    assert bob["office"] == "Office-3001" and bob["result"] == "declined", d.transcript
    assert bob["robot"] == "cobot1" and bob["cancel_status"] == 0
    assert alice["office"] == "Office-7002" and alice["result"] == "escorted"
    assert alice["robot"] == "cobot1"
    state = d.state("cobot1")
    assert state["task_ids"] == [alice["task"]], "the declined booking is still scheduled"
    assert state["task_kinds"] == ["escort"] and state["available"] is False
    # Tank said it all through its MRTM, to its own speech provider
    d.speech.wait_for_output("Manuela Veloso is in Office-7002.", 5)
    assert "cobot1 will meet you at the elevator on floor 7" in d.transcript
    # every message on the team bus decodes with the project's types
    time.sleep(0.5)
    logger.stop()
    kinds = {}
    envelopes = EnvelopeCodec(load_key(d.key_file))
    for event in lcm.EventLog(str(log), "r"):
        if event.channel == "LCM_SELF_TEST":    # LCM's own udpm start-up probe
            continue
        # the struct comes first, so LCM's own decoder (lcm-spy's) reads it from the signed
        # bytes as they are; the signature trails it
        inner = envelopes.open(event.channel, event.data).payload
        if event.channel == channels.BOOKINGS:   # Tank's bookings table (mrtm.core.bookings)
            decode_bookings(inner)
            kinds["bookings"] = kinds.get("bookings", 0) + 1
            continue
        kind, _ = codec.decode(inner, event.channel)
        lcm_type = codec._DECODERS[event.data[:8]][0][2]
        assert lcm_type.decode(event.data).encode() == lcm_type.decode(inner).encode()
        kinds[kind] = kinds.get(kind, 0) + 1
    # (acks only for calls still running ACK_DELAY_S after they arrived: a quick
    # reply is its own ack)
    assert kinds.get("request", 0) >= 4 and kinds.get("reply", 0) >= 4
    assert kinds.get("announce", 0) >= 3 and kinds.get("bookings", 0) >= 1


def test_a_cobot_node_calls_speech_provided_only_by_tank(deployment):
    d = deployment
    d.cobot("cobot1")
    d.tank()
    d.watcher.wait_for({"cobot1", "tank"})
    run = subprocess.run(["rosservice", "call", "/cobot1/mrtm/Speech/say",
                          "message: 'Hello Tank, this is cobot1.'"], env=d.roscore.env,
                         capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
    assert "success: True" in run.stdout
    d.speech.wait_for_output("Hello Tank, this is cobot1.", 5)


def test_two_cobots_share_bookings_then_no_robot_available(deployment):
    d = deployment
    d.cobot("cobot1", d.own_roscore())
    d.cobot("cobot2", d.own_roscore())
    d.tank()
    d.watcher.wait_for({"cobot1", "cobot2", "tank"})
    transport, tank = _tank_client(d)
    try:
        now = time.time()
        window = {"room": "Office-7412", "start": now, "end": now + 600}
        first = tank.call("Escort", "escort", window)["taskId"]
        assert first.startswith("cobot1:")
        d.watcher.wait_for({"cobot1"})
        second = tank.call("Escort", "escort", window)["taskId"]
        assert second.startswith("cobot2:")
        with pytest.raises(NoProvider, match="no robot available for Escort.escort"):
            tank.call("Escort", "escort", window)
        assert tank.call("Escort", "cancelTask", {"taskId": first}) == {"status": 0}
        # the cancel's reply and cobot1's announce that it is free travel separately: it is
        # bookable again once its announce reached Tank (one announce period at most)
        end = time.monotonic() + 5.0
        while True:
            try:
                third = tank.call("Escort", "escort", window)["taskId"]
                break
            except NoProvider:
                if time.monotonic() > end:
                    raise
                time.sleep(0.1)
        assert third.startswith("cobot1:")
    finally:
        transport.close()


def test_a_killed_cobot_leaves_the_registry_and_calls_go_to_the_other(deployment):
    d = deployment
    cobot1 = d.cobot("cobot1", d.own_roscore())
    d.cobot("cobot2", d.own_roscore())
    d.tank()
    d.watcher.wait_for({"cobot1", "cobot2", "tank"})
    cobot1.kill()
    gone_after = d.watcher.wait_gone("cobot1", timeout=3.0 + 1.5)
    assert gone_after <= 3.0 + 1.0     # the lease, plus one announce period of slack
    transport, tank = _tank_client(d)
    try:
        now = time.time()
        got = tank.call("Navigation", "goto", {"place": "Office-3001", "start": now,
                                               "end": now + 300})
        assert got["taskId"].startswith("cobot2:")
    finally:
        transport.close()


def test_errors_come_back_as_replies_within_the_deadline(deployment):
    d = deployment
    d.cobot("cobot1")
    d.directory()
    d.tank()
    d.watcher.wait_for({"cobot1", "directory", "tank"})
    transport, tank = _tank_client(d)
    try:
        from mrtm.core.errors import BadArguments, NotFound
        t0 = time.monotonic()
        with pytest.raises(NotFound, match="No one called 'Nobody' is in the directory"):
            tank.call("Directory", "people2office", {"personName": "Nobody"})
        with pytest.raises(BadArguments, match="'Office-9999' is not a place"):
            tank.call("Escort", "escort", {"room": "Office-9999", "start": time.time(),
                                           "end": time.time() + 60})
        with pytest.raises(BadArguments, match="argument 'start': not an ISO 8601 time: 'soon'"):
            tank.call("Escort", "escort", {"room": "Office-7412", "start": "soon",
                                           "end": time.time() + 60})
        assert time.monotonic() - t0 < 5
    finally:
        transport.close()
