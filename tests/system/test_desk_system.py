"""Tank's desk as visitors meet it, every part a real process: the shipped scripted visitors
(config/desk_visitors.yaml) play each turn of the conversation against two CoBots, the
directory agent and Tank; a CoBot asking the directory gets the same candidates."""
import subprocess
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
#: Words from inside the system that a visitor must never hear.
INSIDE = ("NotFound", "Ambiguous", "NoProvider", "Busy", "(12)", "(13)", "(4)", "Office-7002:",
          "people2office", "No one called")


def test_scripted_visitors_play_every_turn_of_the_desk(deployment):
    d = deployment
    for robot in ("cobot1", "cobot2"):       # with their tour guides, who take the visitors
        d.cobot(robot, d.own_roscore(), guide=True, services=(
            "mrtm/Escort/escort", "tour_guide/TourGuide/registerVisitor"))
    d.directory()
    d.tank()
    d.watcher.wait_for({"cobot1", "cobot2", "directory", "tank"})
    visitors = yaml.safe_load((ROOT / "config/desk_visitors.yaml").read_text())["visitors"]
    log = d.tmp / "desk.log"
    outcomes = d.receptionist(visitors, timeout=120, log=log)
    assert len(outcomes) == len(visitors)               # served in order, one outcome each
    got = {v["name"]: o for v, o in zip(visitors, outcomes)}
    for v, o in got.items():    # a touring visitor without consent is not even named there
        assert ("name" in o) == (o.get("consent") is not False) and o.get("name", v) == v
    said = [line[6:] for line in d.transcript.splitlines() if line.startswith("TANK: ")]
    assert not [s for s in said if any(word in s for word in INSIDE)], said

    assert (got["Bob"]["office"], got["Bob"]["result"]) == ("Office-3001", "declined")
    assert "Reid Simmons is in Office-3001." in said
    assert (got["Cleo"]["office"], got["Cleo"]["result"]) == ("Office-3001", "declined")
    assert got["Dana"]["office"] == "Office-4010" and got["Dana"]["asked"] == ["Manu",
                                                                             "Manuel Ruiz"]
    assert "I know more than one person by that name. Did you mean Manuel Ruiz or Manuela " \
           "Veloso?" in said
    assert got["Ed"]["office"] == "Office-7002" and got["Ed"]["asked"] == ["Nemo", "veloso"]
    assert "I am sorry, I cannot find Nemo in the directory." in said
    assert got["Finn"]["result"] == "gave_up"
    assert got["Gus"]["result"] == "unknown_person" and len(got["Gus"]["asked"]) == 3
    assert got["Alice"]["result"] == "escorted" and got["Alice"]["office"] == "Office-7002"
    assert got["Hana"]["result"] == "tour_booked" and got["Hana"]["visitor"].startswith("v-")
    assert got["Hana"]["interests"] == ["history", "architecture"]
    assert {got["Alice"]["robot"], got["Hana"]["robot"]} == {"cobot1", "cobot2"}
    assert (got["Jo"]["result"], got["Jo"]["task"]) == ("tour_joined", got["Hana"]["task"])
    assert f"Your group is with {got['Hana']['robot']}; please meet it at {got['Jo']['meet']}. " \
           "Enjoy the tour!" in said             # at the elevator, or where the group is
    assert got["Ivo"]["wants"] == "tour" and got["Ivo"]["result"] == "no_guide"
    assert "I am sorry, Ivo, no tour guide is free right now. Please ask me again in a few " \
           "minutes." in said
    # a miss never starts over: one greeting per visitor
    assert said.count("Hello, I am Tank, the receptionist. What is your name?") == len(visitors)
    # the details are in the log, as such
    details = log.read_text()
    assert "Directory.people2office: NotFound (12): No one called 'Nemo' is in the " \
           "directory." in details
    assert 'Ambiguous (13): Did you mean "Manuel Ruiz" or "Manuela Veloso"?' in details
    assert "TourGuide.startTour: NoProvider (4)" in details
    # and only the bookings kept are on the robots
    kinds = sorted(k for r in ("cobot1", "cobot2")
                   for k in d.state(r, d.cores[int(r[-1]) - 1])["task_kinds"])
    assert kinds == ["escort", "tour"]


def test_a_cobot_asking_the_directory_gets_the_candidates(deployment):
    d = deployment
    d.cobot("cobot1")
    d.directory()
    d.watcher.wait_for({"cobot1", "directory"})

    def ask(name):
        run = subprocess.run(["rosservice", "call", "/cobot1/mrtm/Directory/people2office",
                              f"personName: '{name}'"], env=d.roscore.env,
                             capture_output=True, text=True, timeout=30)
        assert run.returncode == 0, run.stderr
        return yaml.safe_load(run.stdout)

    reply = ask("manu")
    assert reply["success"] is False and reply["code"] == 13, reply
    assert reply["error"] == 'Did you mean "Manuel Ruiz" or "Manuela Veloso"?'
    assert ask("VELOSO")["office"] == "Office-7002"
