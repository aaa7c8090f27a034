"""`make demo`'s day, run as the user runs it (minus make): it ends by itself, serves every
visitor, loses and duplicates nobody, and leaves a decodable team-bus log, a rosbag per
CoBot and a report."""
import json
import subprocess
import sys
from pathlib import Path

import lcm
import pytest

from mrtm.teambus.keys import load_key
from mrtm.teambus.signing import EnvelopeCodec

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("team_bus", ["lcm", "zenoh"])
def test_the_demo_day(tmp_path, isolated, team_bus):
    # on Zenoh the day is the same, and its log, recorded by mrtm-team record, too
    out = tmp_path / "demo"
    run = subprocess.run([sys.executable, "-m", "mrtm.demo.run", "--out", out, "--port", "0",
                          "--team-bus", team_bus],
                         capture_output=True, text=True, timeout=240, cwd=ROOT)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert s["visitors"] == 9 and s["escorted"] == 1 and s["escorts_declined"] == 1
    assert s["toured"] == 7 and s["robots"] == ["tank", "cobot1", "cobot2"]
    assert s["participants_lost"] == 0 and s["participants_duplicated"] == 0
    assert sorted(p for g in s["groups"].values() for p in g) == sorted(
        ["anna", "carlos", "dmitri", "emma", "farah", "george", "hana"])
    assert 0.5 < s["coverage"] <= 1.0 and s["transfers"] >= 1
    assert s["team_bus"]["messages"] > 100 and s["team_bus"]["undecoded"] == 0
    assert s["team_bus"]["kinds"]["collab:Commit"] >= 1
    log = Path(s["team_bus"]["log"])
    assert log == out / "team_bus.lcmlog"
    opener = EnvelopeCodec(load_key(out / "team.key"))
    events = [e for e in lcm.EventLog(str(log), "r") if e.channel != "LCM_SELF_TEST"]
    assert len(events) == s["team_bus"]["messages"]
    assert all(opener.open(e.channel, e.data) for e in events)     # every one signed
    for robot in ("cobot1", "cobot2"):         # a rosbag per CoBot, beside the team bus's log
        bag = s["bags"][robot]
        assert Path(bag["bag"]) == out / f"{robot}.bag"
        for topic in ("/tf", "/tf_static", f"/{robot}/pose", f"/{robot}/odom",
                      f"/{robot}/behaviours/state", "/diagnostics", f"/{robot}/tour_guide/path"):
            assert bag["topics"].get(topic, 0) > 0, (robot, topic, bag["topics"])
    report = (out / "report.html").read_text()
    assert "A day of reception and tours" in report and report.count("data:image/png") >= 3
    assert "the day is over" in run.stdout


def test_a_person_at_the_keyboard_plays_the_visitor(isolated, tmp_path):
    run = subprocess.run([ROOT / "launch_scripts/receptionist", "--out", tmp_path / "desk",
                          "--port", "0"],
                         input="Dana\ntour\nresearch, history\nEd\nvisit\nManuela Veloso\nyes\n",
                         capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    out = run.stdout
    assert "TANK: Your guide cobot1 will meet you at Elevator-1." in out
    assert "(Dana meets cobot1 at Elevator-1 and joins the tour)" in out
    assert "TANK: Manuela Veloso is in Office-7002." in out
    assert "cobot2 will meet you at the elevator on floor 7" in out
    assert "cobot1: group dana;" in out
