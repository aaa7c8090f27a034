"""`make demo`'s day, run as the user runs it (minus make): it ends by itself, serves every
visitor, loses and duplicates nobody, and leaves a decodable team-bus log, a rosbag per
CoBot and a report."""
import base64
import json
import re
import subprocess
import sys
from pathlib import Path

import lcm
import pytest
import yaml

from mrtm.teambus import channels
from mrtm.security.identity import RobotScheme, RosterHolder, load_identity, load_roster
from mrtm.security.signing import EnvelopeCodec
from mrtm.wire.logs import log_opener, read_team_log

ROOT = Path(__file__).resolve().parents[2]


def _forms(token: str, hex_forms: bool = True) -> set[bytes]:
    """``token`` in every encoding it could be found in: UTF-8, UTF-16, hex (unless not
    ``hex_forms``), base64 (each alignment), in its own, lower and upper case."""
    out = set()
    for t in {token, token.lower(), token.upper()}:
        raw = t.encode()
        out |= {raw, t.encode("utf-16-le"), t.encode("utf-16-be")}
        if hex_forms:
            out |= {raw.hex().encode(), raw.hex().upper().encode()}
        for pad in range(3):        # the base64 of the token wherever it starts
            b64 = base64.b64encode(b"\0" * pad + raw)
            out.add(b64[4 * ((pad + 2) // 3):-4 or None] if len(b64) > 8 else b64)
    return {f for f in out if len(f) >= 3}


def _no_personal_data(log: bytes, shortest: int = 4, hex_forms: bool = True) -> None:
    """None of the day's visitors' names, origins or cities is in ``log``, in any form of
    ``shortest`` bytes or more (shorter ones: as a word, between punctuation). A recording's
    raw bytes are scanned with ``shortest=8``: its signatures and numbers are random bytes,
    which hold any 4-byte form now and then (found: 'aXRy', base64 of "itr" of Dmitri, in a
    recorded probe's signature), never an 8-byte one; what its messages say is scanned
    decoded, as text, down to the shortest, but for hex forms (``hex_forms=False``): a
    decoded message holds random hex ids (pseudonyms, request and boot ids), which hold
    any short hex form now and then (found: '757361', hex of "usa", in a pseudonym)."""
    day = yaml.safe_load((ROOT / "config" / "visitors.yaml").read_text())
    people = [v for item in day["day"] for v in ([item["visitor"]] if "visitor" in item
                                                  else item.get("tour", []))]
    tokens = {str(p[k]) for p in people for k in ("id", "name", "origin") if k in p}
    tokens |= {str(a[k]) for a in day["answers"].values() for k in ("origin", "city")}
    punct = rb"[ -/:-@\[-`{-~]"
    # a sealed field's base64 is ciphertext (that it opens only with the key is tested
    # apart): random base64 text holds any 4-character form now and then (found once:
    # 'b3Jn', the base64 of "org" of George, inside a sealed sentence), so it is not read
    log = re.sub(rb"sealed:[A-Za-z0-9+/]+=*", b"sealed:", log)
    for token in sorted(tokens):
        for form in _forms(token, hex_forms):
            if len(form) >= 4:
                if len(form) >= shortest:
                    assert form not in log, (token, form)
            else:                   # a short one: as a word, between punctuation
                assert not re.search(punct + re.escape(form) + punct, log), (token, form)


def _said_in_bag(path: Path) -> bytes:
    """Every message of a rosbag, as text (each field by name, as rostopic echo prints it)."""
    import rosbag
    with rosbag.Bag(str(path)) as bag:
        return "\n".join(str(msg) for _, msg, _ in bag.read_messages()).encode()


@pytest.mark.parametrize("team_bus", ["lcm", "zenoh"])
def test_the_demo_day(tmp_path, isolated, team_bus):
    # on Zenoh the day is the same, and its log, recorded by mrtm-team record, too
    out = tmp_path / "demo"
    run = subprocess.run([sys.executable, "-m", "mrtm.demo.run", "--out", out, "--port", "0",
                          "--team-bus", team_bus],
                         capture_output=True, text=True, timeout=240, cwd=ROOT)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert s["visitors"] == 11 and s["escorted"] == 1 and s["escorts_declined"] == 1
    assert s["toured"] == 9 and s["robots"] == ["tank", "cobot1", "cobot2"]   # Anna twice
    assert s["participants_lost"] == 0 and s["participants_duplicated"] == 0
    assert sorted(p for g in s["groups"].values() for p in g) == sorted(
        ["anna", "carlos", "dmitri", "emma", "farah", "george", "hana", "ivan"])
    # every visitor of a tour came through Tank's desk: a group's first booked the guide,
    # the others and Ivan, who came late, joined that tour
    results = {}                      # each visitor's first time at the desk
    for o in s["reception"]:
        if o["wants"] == "tour":
            results.setdefault(o["name"], (o["result"], o.get("task")))
    assert results["Anna"][0] == results["Farah"][0] == "tour_booked"
    assert {results[n] for n in ("Anna", "Carlos", "Dmitri", "Emma", "Ivan")} == \
        {("tour_booked", results["Anna"][1]), ("tour_joined", results["Anna"][1])}
    assert results["Farah"][1] != results["Anna"][1]
    assert 0.5 < s["coverage"] <= 1.0 and s["transfers"] >= 1
    # Anna left and came back with her code: her guide knew what she had heard, and told
    # her again only what others of her group had not heard
    anna, = s["returning"]
    assert anna["visitor"] == "anna" and anna["heard_before"] > 0, anna
    assert anna["first_visit"] and set(anna["second_visit"]) - set(anna["first_visit"])
    assert anna["told_again_for_nobody"] == [], anna
    # the operator's content change from the interface's form: taken by both guides, the
    # new item told, the retired one never again
    change, = s["content_changes"]
    assert change["published"] == "interface#1" and change["taken_by"] == ["cobot1", "cobot2"]
    assert change["item_told_by"] and change["retired_told_after"] == 0, change
    assert s["team_bus"]["messages"] > 100 and s["team_bus"]["undecoded"] == 0
    assert s["team_bus"]["kinds"]["collab:Commit"] >= 1
    log = Path(s["team_bus"]["log"])
    assert log == out / "team_bus.lcmlog"
    # every robot spoke as itself, under the day's roster: what all check is signed, a
    # call's message carries its pair's MAC, which its addressee's identity checks
    opener = log_opener(out / "roster.json")
    events = [e for e in lcm.EventLog(str(log), "r") if e.channel != "LCM_SELF_TEST"]
    assert len(events) == s["team_bus"]["messages"]
    holder = RosterHolder(load_roster(out / "roster.json"))
    addressees = {}
    for e in events:
        to = channels.addressee(e.channel)
        if to is None:
            assert opener.open(e.channel, e.data)
            continue
        if to not in addressees:
            addressees[to] = EnvelopeCodec(RobotScheme(holder, load_identity(out / f"{to}.id")))
        assert addressees[to].open(e.channel, e.data)
    assert {"tank", "directory"} <= set(addressees)
    _no_personal_data(log.read_bytes(), shortest=8)
    decoded = "\n".join(repr(m.value) for m in read_team_log(log, opener)).encode()
    _no_personal_data(decoded, hex_forms=False)   # every message decoded, as text
    for robot in ("cobot1", "cobot2"):         # a rosbag per CoBot, beside the team bus's log
        bag = s["bags"][robot]
        assert Path(bag["bag"]) == out / f"{robot}.bag"
        for topic in ("/tf", "/tf_static", f"/{robot}/pose", f"/{robot}/odom",
                      f"/{robot}/behaviours/state", "/diagnostics", f"/{robot}/tour_guide/path"):
            assert bag["topics"].get(topic, 0) > 0, (robot, topic, bag["topics"])
        _no_personal_data(Path(bag["bag"]).read_bytes(), shortest=8)
        _no_personal_data(_said_in_bag(Path(bag["bag"])), hex_forms=False)   # captions
    # cobot1 speaks through Tank (sealed on the bus), and no log of the day names anyone
    assert "Speech" not in yaml.safe_load((out / "config/cobot1.yaml").read_text())["providers"]
    said = channels.request(channels.TEAM_PREFIX, "tank", "Speech", "say")
    assert sum(e.channel == said for e in events) >= 3      # the guide's questions, by name
    logs = [p for p in (out / "logs").rglob("*") if p.is_file()]
    assert any(p.name == "tank-speech.log" for p in logs) and len(logs) > 10
    for path in logs:
        data = path.read_bytes()
        # text down to the shortest form; a binary recording's raw bytes (random in part)
        text = b"\0" not in data     # a log's text holds random hex ids too
        _no_personal_data(data, shortest=4 if text else 8, hex_forms=not text)
    report = (out / "report.html").read_text()
    assert "A day of reception and tours" in report and report.count("data:image/png") >= 3
    table = report[report.index("<table>"):report.index("</table>")]
    assert "<th>Team bus</th>" in table and "cobot1&#x27;s rosbag" in table
    assert not re.search(r"[{\[]", table), table          # read as a person would
    assert "the day is over" in run.stdout


def test_the_demo_day_with_three_cobots(tmp_path, isolated):
    out = tmp_path / "demo3"
    run = subprocess.run([sys.executable, "-m", "mrtm.demo.run", "--out", out, "--port", "0",
                          "--visitors", ROOT / "config" / "visitors_three.yaml"],
                         capture_output=True, text=True, timeout=240, cwd=ROOT)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert s["robots"] == ["tank", "cobot1", "cobot2", "cobot3"]
    assert s["visitors"] == 12 and s["toured"] == 10
    assert s["participants_lost"] == 0 and s["participants_duplicated"] == 0
    # each visitor of a tour in one guide's group (the day's ids are their names)
    toured = sorted(o["name"].lower() for o in s["reception"] if o["wants"] == "tour")
    assert sorted(p for g in s["groups"].values() for p in g) == toured, s["groups"]
    assert set(s["groups"]) <= {"cobot1", "cobot2", "cobot3"}
    # three tours booked, one per guide; everyone else joined one of them
    booked = {o["robot"] for o in s["reception"] if o.get("result") == "tour_booked"}
    assert booked == {"cobot1", "cobot2", "cobot3"}, s["reception"]
    assert s["transfers"] >= 1 and s["team_bus"]["undecoded"] == 0
    for robot in ("cobot1", "cobot2", "cobot3"):       # every guide a real ROS node
        assert s["bags"][robot]["topics"].get(f"/{robot}/tour_guide/path", 0) > 0


def test_a_person_at_the_keyboard_plays_the_visitor(isolated, tmp_path):
    run = subprocess.run([ROOT / "launch_scripts/receptionist", "--out", tmp_path / "desk",
                          "--port", "0"],
                         # each visitor first names a language (Enter: English)
                         # Dana has no return code, and wants one
                         input="\nDana\ntour\n\nresearch, history\nyes\nyes\n29\nGreece\n"
                               "\nEd\nvisit\nManuela Veloso\nyes\n",
                         capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    out = run.stdout
    assert "TANK: Your guide cobot1 will meet you at Elevator-1." in out
    assert "(Dana meets cobot1 at Elevator-1 and joins the tour)" in out
    assert re.search(r"TANK: Your return code is \w{6}-\w\. Please give it at the desk", out)
    assert "TANK: Manuela Veloso is in Office-7002." in out
    assert "cobot2 will meet you at the elevator on floor 7" in out
    assert "cobot1: group Dana;" in out
