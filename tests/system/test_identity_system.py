"""Every robot speaking only as itself, with real processes: Tank, the directory, two CoBot
guides under a team roster, and cobot3, a member with a valid key of its own, trying to be
Tank, to answer for the directory and to commit another guide's participant. Each attempt
is dropped and counted, the team goes on; once revoked, cobot3 is not heard at all."""
import queue
import subprocess
import time
from pathlib import Path

import lcm
import mrtm_lcm
import yaml

from mrtm import catalogue
from mrtm.collab import messages as cm
from mrtm.core.calls import Reply
from mrtm.core.registry import Announce, Position
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec
from mrtm.wire.opener import open_team_bus
from mrtm.tools.keygen import main as keygen
from test_tour_guides import _report, _wait
from tests_support import TWO_GUIDES_CONTENT as CONTENT
from tests_support import TWO_GUIDES_GROUPS as GROUPS
from tests_support import TWO_GUIDES_TOPICS as TOPICS
from tests_support import tank_client

VENV_BIN = Path(__file__).resolve().parents[2] / ".venv" / "bin"
GUIDE = ("Escort", "Navigation", "TourGuide")
MEMBERS = {"tank": ("receptionist", ("Speech",)), "directory": ("agent", ("Directory",)),
           "cobot1": ("companion", GUIDE), "cobot2": ("companion", GUIDE),
           "cobot3": ("companion", ("Escort",)), "operator": ("operator", ())}


def _drops(tank_bus: str) -> dict:
    """Tank's team-bus drops by reason, from its next TANK_DIAGNOSTICS."""
    got = queue.Queue()
    lc = lcm.LCM(tank_bus)
    lc.subscribe("TANK_DIAGNOSTICS", lambda ch, data: got.put(data))
    end = time.monotonic() + 5
    while got.empty() and time.monotonic() < end:
        lc.handle_timeout(100)
    msg = mrtm_lcm.diagnostics_t.decode(got.get_nowait())
    return dict(zip(msg.drop_reasons, msg.drop_counts))


def _announce(robot, provides):
    return codec.encode_announce(Announce(
        robot, "companion", frozenset(provides), True, Position(), int(time.time()), 6.0,
        codec.wire_fingerprints(provides), catalogue.catalogue_fingerprint()),
        int(time.time() * 1e6))


def test_a_member_cannot_be_another_and_a_revoked_one_is_not_heard(deployment):
    d = deployment
    keys = d.under_roster(MEMBERS, "test")      # every config signs as its robot
    d.directory()
    d.tank()
    core1, core2 = d.own_roscore(), d.own_roscore()
    for robot, core in (("cobot1", core1), ("cobot2", core2)):
        d.cobot(robot, core, time_scale=1.0, start_place="Elevator-7")
        group = d.tmp / f"{robot}-group.yaml"
        group.write_text(yaml.safe_dump({"participants": GROUPS[robot]}))
        d.nodes.start(core, "tour_guide", f"_config:={d.config('cobot1', robot)}",
                      f"_content:={CONTENT}", f"_group:={group}",
                      f"_topics:={yaml.safe_dump(TOPICS[robot], default_flow_style=True).strip()}",
                      "_exchange_on:=never", "_start_place:=Elevator-7",
                      namespace=f"/{robot}", services=["tour_guide/report"])
    mallory = open_team_bus(d.team_bus, "cobot3", str(keys / "team.key"),
                            identity_file=str(keys / "cobot3.id"),
                            roster_file=str(keys / "roster.json"))
    operator = open_team_bus(d.team_bus, "operator", str(keys / "team.key"),
                             identity_file=str(keys / "operator.id"),
                             roster_file=str(keys / "roster.json"))
    transport, app = tank_client(d)
    try:
        watcher = open_team_bus(d.team_bus, "w", str(keys / "team.key"),
                                roster_file=str(keys / "roster.json"))
        from mrtm.wire.listeners import TeamListener
        team = TeamListener(watcher.transport)
        team.wait_for({"tank", "directory", "cobot1", "cobot2"}, timeout=20)
        _wait(lambda: _report(core1, "cobot1")["members"] and
              _report(core2, "cobot2")["members"], 20, "both groups")
        before = _drops(d.tank_bus)

        # cobot3, signing as itself, speaks for Tank and for the directory
        for _ in range(3):
            mallory.transport.publish(channels.ANNOUNCE, _announce("tank", {"Speech", "Directory"}))
            mallory.transport.publish(channels.ANNOUNCE, _announce("cobot3", {"Escort", "Directory"}))
            mallory.transport.publish(channels.reply("MRTM_", "tank", "Directory", "people2office"),
                            codec.encode_reply(catalogue.method("Directory", "people2office"),
                                               Reply("tank-1-x", "cobot3", 0, "",
                                                     {"office": "Office-0000", "person": ""})))
            mallory.transport.publish(channels.ack("MRTM_", "cobot1"), codec.encode_ack("c-1", "tank"))
        # ... and commits cobot1's participant to cobot2
        anna = GROUPS["cobot1"][0]["id"]
        for epoch in (5, 50):
            mallory.transport.publish(channels.collab("cobot2"), collab_codec.encode(cm.Commit(
                sender="cobot3", sender_inc=1, to="cobot2", to_inc=epoch % 2, tid=f"cobot3#1:{epoch}",
                pid=anna, epoch=epoch), mallory.sealer))
        time.sleep(2.5)
        after = _drops(d.tank_bus)
        grew = {r: after.get(r, 0) - before.get(r, 0) for r in ("sender_mismatch",
                                                              "not_granted")}
        assert grew["sender_mismatch"] >= 3 and grew["not_granted"] >= 3, (before, after)
        # the team is unaffected: the directory answers, cobot3 provides nothing it may not
        assert app.call("Directory", "people2office",
                        {"personName": "Manuela Veloso"})["office"] == "Office-7002"
        assert "Directory" not in team.robots().get("cobot3", Announce(
            "cobot3", "companion", frozenset(), True, Position(), 0, 1.0)).provides
        assert anna in _report(core1, "cobot1")["members"]
        assert anna not in _report(core2, "cobot2")["members"]

        # cobot3 granted Escort announces as itself and is heard; then it is revoked
        mallory.transport.publish(channels.ANNOUNCE, _announce("cobot3", {"Escort"}))
        _wait(lambda: "cobot3" in team.robots(), 5, "cobot3 registered")
        assert keygen(["roster", str(keys / "roster.json"), "--authority",
                       str(keys / "authority.key"), "revoke", "cobot3"]) == 0
        operator.transport.publish(channels.ROSTER, (keys / "roster.json").read_bytes())
        time.sleep(1.0)
        before = _drops(d.tank_bus).get("unknown_sender", 0)
        for _ in range(3):
            mallory.transport.publish(channels.ANNOUNCE, _announce("cobot3", {"Escort"}))
        time.sleep(1.5)
        assert _drops(d.tank_bus).get("unknown_sender", 0) >= before + 3
        assert app.call("Directory", "people2office",
                        {"personName": "Reid Simmons"})["office"] == "Office-3001"
        team.close()

        # the operator has Anna erased everywhere at once; every guide says what it did
        tool = [VENV_BIN / "mrtm-team", "--bus", d.team_bus, "--key", keys / "team.key",
                "--identity", keys / "operator.id", "--roster", keys / "roster.json"]
        held = subprocess.run([*tool, "holders"], capture_output=True, text=True, timeout=60)
        assert held.returncode == 0 and anna in held.stdout, held.stdout + held.stderr
        forget = subprocess.run([*tool, "forget", anna], capture_output=True, text=True,
                                timeout=60)
        assert forget.returncode == 0, forget.stdout + forget.stderr
        rows = dict(line.split(None, 1) for line in forget.stdout.splitlines())
        assert rows["cobot1"] == f"erased {anna}" and set(rows) == {"cobot1", "cobot2"}
        held = subprocess.run([*tool, "holders"], capture_output=True, text=True, timeout=60)
        assert anna not in held.stdout and held.returncode == 0, held.stdout
        assert anna in _report(core1, "cobot1")["members"]      # still touring, unnamed
    finally:
        for t in (transport, mallory, operator):
            t.close()
