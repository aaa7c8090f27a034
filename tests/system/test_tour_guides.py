"""Two CoBots touring as real processes, each with its own roscore, on one isolated team
bus: they meet on a floor, exchange only deltas, and a participant moves to the guide
that matches them better; both knowledge bases then agree on what they know."""
import subprocess

import yaml

from tests_support import TWO_GUIDES_CONTENT as CONTENT
from tests_support import TWO_GUIDES_GROUPS as GROUPS
from tests_support import TWO_GUIDES_TOPICS as TOPICS
from tests_support import until as _wait


def _report(core, robot, participant=""):
    run = subprocess.run(["rosservice", "call", f"/{robot}/tour_guide/report",
                          f"participant: '{participant}'"], env=core.env,
                         capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stderr
    return yaml.safe_load(run.stdout)


def _guide(d, robot, core):
    group = d.tmp / f"{robot}-group.yaml"
    group.write_text(yaml.safe_dump({"participants": GROUPS[robot]}))
    return d.cobot(robot, core, time_scale=20.0, start_place="Elevator-7", guide=True,
                   content=CONTENT, group=group, strategy="interests",
                   topics=yaml.safe_dump(TOPICS[robot], default_flow_style=True).strip(),
                   services=["tour_guide/report"])


def test_two_guides_meet_exchange_deltas_and_move_a_participant(deployment):
    d = deployment
    core1, core2 = d.own_roscore(), d.own_roscore()
    _guide(d, "cobot1", core1)
    _guide(d, "cobot2", core2)
    _wait(lambda: "bob" in _report(core2, "cobot2")["members"], 40, "Bob to move to cobot2")
    r1, r2 = _report(core1, "cobot1", "bob"), _report(core2, "cobot2", "bob")
    assert r1["members"] == ["anna"] and sorted(r2["members"]) == ["bob", "carl"]
    # cobot2 learnt from the delta all that cobot1 told Bob (and tells him more since)
    assert {"lab_intro", "vision_intro"} <= set(r1["knowledge"]) <= set(r2["knowledge"])
    deltas = r1["deltas_sent"]
    assert deltas and deltas[0] > 0
    _wait(lambda: _report(core1, "cobot1")["topic"] == "" and
          _report(core2, "cobot2")["topic"] == "", 60, "both tours to finish")
    # each takes the other's context once more: cobot1 learns what cobot2 told Bob, and
    # cobot1, with nothing new to tell, sends (almost) nothing
    before = len(deltas := _report(core1, "cobot1")["deltas_sent"])
    for robot, core in (("cobot1", core1), ("cobot2", core2)):
        subprocess.run(["rosservice", "call", f"/{robot}/tour_guide/exchange", "all: true"],
                       env=core.env, capture_output=True, text=True, timeout=30, check=True)
    later = _wait(lambda: (r := _report(core1, "cobot1")["deltas_sent"])[before:] and r, 15,
                  "a second delta from cobot1")
    assert later[-1] < max(deltas) and later[-1] <= 16
    _wait(lambda: _report(core1, "cobot1", "bob")["knowledge"] ==
          _report(core2, "cobot2", "bob")["knowledge"], 15,
          "both knowledge bases to agree on what Bob knows")
    assert "bob" not in _report(core1, "cobot1")["members"]
