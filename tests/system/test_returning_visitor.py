"""A visitor who comes back, every part a real process: Rui tours with cobot1 and leaves
with a return code; cobot1 forgets Rui once the retention time is over (a few seconds
here); on the second visit cobot1 is busy and cobot2, which only heard what cobot1 told
Rui, guides Rui and tells nothing Rui heard before. A mistyped code is told as wrong, and
after `mrtm-team forget CODE` the code finds no one."""
import re
import subprocess
import time
from pathlib import Path

from mrtm.collab.status import GuideCommand, Member, TourRecord
from mrtm.teambus import channels
from mrtm.wire import collab_codec
from mrtm.wire.opener import open_team_bus
from tests_support import until

ROOT = Path(__file__).resolve().parents[2]
CONTENT = Path(__file__).with_name("spanish_tour.ttl")
SERVICES = ["tour_guide/TourGuide/registerVisitor", "mrtm/TourGuide/startTour"]
PARAMS = {"tour_guide": {"exchange_on": "never", "retention_s": 3.0}}


def _visit(d, **answers):
    rui = {"name": "Rui", "wants": "tour", "interests": "research, people", "consent": "no",
           "join": "no", **answers}
    out, = d.receptionist([rui], timeout=90, log=d.tmp / "desk.log")
    return out, d.transcript


def test_a_returning_visitor_hears_nothing_twice_and_a_forgotten_code_finds_no_one(deployment):
    d = deployment
    for robot in ("cobot1", "cobot2"):
        d.cobot(robot, guide=True, content=CONTENT, topics="[research, people]",
                start_place="Elevator-7", time_scale=20.0, services=SERVICES, params=PARAMS)
    d.tank()
    d.watcher.wait_for({"cobot1", "cobot2", "tank"})
    bus = open_team_bus(d.team_bus, "test-operator", str(d.key_file))
    told: list[TourRecord] = []

    def on_record(channel, data):
        try:
            r = collab_codec.decode_record(data, bus.sealer)
        except Exception:       # another kind of record, or a picture
            return
        if isinstance(r, TourRecord):
            told.append(r)
    bus.transport.subscribe(channels.exactly(channels.RECORD), on_record)
    try:
        first, said = _visit(d, return_code="", remember="yes")
        assert first["result"] == "tour_booked" and first["return_code"], first
        rui, guide = first["visitor"], first["robot"]

        def end_tour(robot, task, command_id):
            """The tour ends: the operator takes Rui out of the group, the booking is
            cancelled, and the guide forgets Rui after the retention time."""
            bus.transport.publish(channels.command(robot), collab_codec.encode_command(
                GuideCommand(robot, "remove", Member(rui), id=command_id), bus.sealer))
            d.rosservice(robot, "mrtm/Navigation/cancelTask", f"taskId: '{task}'")
            until(lambda: not d.rosservice(robot, "tour_guide/report",
                                           f"participant: '{rui}'")["knowledge"], 30,
                  f"{robot} forgetting Rui after the retention time")
        code = re.search(r"Your return code is (\w{6}-\w)\.", said).group(1)
        assert code.replace("-", "") not in rui
        heard = until(lambda: {r.content for r in told if rui in r.members}
                      if len({r.content for r in told if rui in r.members}) >= 2 else None,
                      60, "Rui hearing two items")
        end_tour(guide, first["task"], "op-1")
        heard = {r.content for r in told if rui in r.members}
        other = "cobot2" if guide == "cobot1" else "cobot1"
        # the guide of the first visit is booked for another group: the other takes Rui
        now = int(time.time())
        held = d.rosservice(guide, "mrtm/TourGuide/startTour", f"{{startPlace: Elevator-7, "
                            f"start: {{secs: {now}, nsecs: 0}}, end: {{secs: {now + 3600}, "
                            f"nsecs: 0}}, language: '', guide: {guide}}}")
        assert held["success"] and held["taskId"].startswith(guide), held
        until(lambda: not d.state(guide)["available"], 10, f"{guide} allocated")
        typo = code[:-1] + ("2" if code[-1] != "2" else "3")
        back, said = _visit(d, return_code=[typo, code])
        assert "TANK: That is not a return code: six letters and digits, a dash and one more " \
               "(K7Q2M9-X). Please check it, or press Enter." in said
        assert back.get("robot") == other, (back, (d.tmp / "desk.log").read_text())
        assert back["returning"] and back["visitor"] == rui
        assert back["heard_before"] == len(heard), (back, heard)
        assert f"Your guide knows the {len(heard)} items you heard before" in said
        known = set(d.rosservice(other, "tour_guide/report", f"participant: '{rui}'")
                    ["knowledge"])
        assert heard <= known
        # Rui's second tour: what is told to Rui now is all new
        until(lambda: [r for r in told if rui in r.members and r.robot == other], 60,
              f"{other} telling Rui an item")
        time.sleep(3)
        second = [r.content for r in told if rui in r.members and r.robot == other]
        assert not set(second) & heard and len(second) == len(set(second)), (heard, second)

        # erased: the code finds no one any more
        run = subprocess.run([ROOT / ".venv/bin/mrtm-team", "--bus", d.team_bus, "--key",
                              d.key_file, "forget", code.lower()], capture_output=True,
                             text=True, timeout=60)
        assert run.returncode == 0 and f"erased {rui}" in run.stdout, run.stdout + run.stderr
        end_tour(other, back["task"], "op-2")
        again, said = _visit(d, return_code=code)
        assert again.get("returning") and again["heard_before"] == 0, (
            again, (d.tmp / "desk.log").read_text())
        assert "TANK: I have no record of an earlier visit with that code" in said
    finally:
        bus.transport.close()
