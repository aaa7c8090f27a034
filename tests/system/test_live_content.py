"""Content that changes while the robots run, every part a real process: two guides and
Tank under a team roster. cobot2's tour guide is stopped; the operator alice publishes a
new research item at Office-7004 (ahead of cobot1's group) with ``mrtm-kb publish``, then
retires the vision group in the Robot Guide Interface's content form (a browser), while
cobot1 drives to its first stop. cobot1 tells the new item
in its next plan and never the retired one; cobot2's guide, started again, has both
changes from cobot1 (no file of its own). A receptionist cannot publish."""
import re
import subprocess
import threading
import time
from pathlib import Path

import yaml

from mrtm.kb.changes import ContentHave
from mrtm.launch.browser import chromium, log_in
from mrtm.security.keys import generate_key
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec
from mrtm.wire.opener import open_team_bus
from tests_support import until

VENV_BIN = Path(__file__).resolve().parents[2] / ".venv" / "bin"
CONTENT = Path(__file__).with_name("live_content.ttl")
GUIDE = ("Escort", "Navigation", "TourGuide")
MEMBERS = {"tank": ("receptionist", ("Speech",)), "cobot1": ("companion", GUIDE),
           "cobot2": ("companion", GUIDE), "alice": ("operator", ())}
DRONES = """@prefix gt: <http://example.org/mrtm/guided_tour#> .
@prefix : <http://example.org/mrtm/data#> .
:drone_cage a gt:Content ; gt:hasMetadata gt:introduction , gt:research ;
    gt:onLocation :Office-7004 ; gt:tourInformation "The drone cage."@en ,
    "La jaula de drones."@es .
"""
SAYS = re.compile(r"SAYS \[(\w+), voice ([\w-]+)\]: (.*)")


class ContentWatch:
    """What each guide says it has, and the items each told, heard on the team bus."""

    def __init__(self, bus):
        self.haves: dict[str, dict] = {}
        self.told: list[tuple[str, str]] = []
        self.lock = threading.Lock()
        bus.transport.subscribe(channels.exactly(channels.CONTENT), self._content)
        bus.transport.subscribe(channels.exactly(channels.RECORD), self._record)
        self.sealer = bus.sealer

    def _content(self, channel, data):
        msg = collab_codec.decode_content(data)
        if isinstance(msg, ContentHave) and not msg.ask:
            with self.lock:
                self.haves[msg.robot] = dict(msg.version)

    def _record(self, channel, data):
        try:
            r = collab_codec.decode_record(data, self.sealer)
        except codec.DecodeError:
            return
        if type(r).__name__ == "TourRecord":
            with self.lock:
                self.told.append((r.robot, r.content))

    def has(self, robot):
        with self.lock:
            return self.haves.get(robot)

    def told_by(self, robot):
        with self.lock:
            return [c for r, c in self.told if r == robot]


def retire_in_the_form(url, secret, item):
    """An operator fills in the interface's content form: retire ``item``."""
    from selenium.webdriver.common.by import By
    browser = chromium()
    try:
        log_in(browser, url, secret)
        form = until(lambda: browser.find_element(By.ID, "content-form"), 20, "the form")
        form.find_element(By.NAME, "retire").send_keys(item)
        form.find_element(By.TAG_NAME, "button").click()
        status = until(lambda: browser.find_element(By.ID, "content-status").text, 20,
                       "the interface's answer")
        assert status.startswith("published alice#2: 0 item(s) described, 1 retired; "
                                 "taken by cobot1"), status
    finally:
        browser.quit()


def test_an_operator_changes_the_content_while_the_guides_run(deployment):
    d = deployment
    keys = d.under_roster(MEMBERS, "gates")     # every config signs as its robot
    d.tank()
    guides = {}

    def start_guide(robot, core, topics, group):
        path = d.tmp / f"{robot}-group.yaml"
        path.write_text(yaml.safe_dump({"participants": group}))
        guides[robot] = d.nodes.start(
            core, "tour_guide", f"_config:={d.config('cobot1', robot)}", f"_content:={CONTENT}",
            f"_group:={path}", f"_topics:={topics}", "_exchange_on:=never",
            "_start_place:=Elevator-7", namespace=f"/{robot}", services=["tour_guide/report"])

    cores = {"cobot1": d.own_roscore(), "cobot2": d.own_roscore()}
    for robot, core in cores.items():
        # half speed: the two changes reach cobot1 on its way to the lab, 12 m (24 s) off
        d.cobot(robot, core, time_scale=0.5, start_place="Elevator-7")
    watcher = open_team_bus(d.team_bus, "watch", str(keys / "team.key"),
                            roster_file=str(keys / "roster.json"))
    watch = ContentWatch(watcher)
    start_guide("cobot2", cores["cobot2"], "[architecture]",
                [{"id": "carl", "name": "Carl", "interests": ["architecture"]}])
    until(lambda: watch.has("cobot2") == {}, 20, "cobot2 saying it has no change yet")
    guides["cobot2"].stop()                        # down while the content changes

    def publish(*args, identity="alice"):
        return subprocess.run(
            [VENV_BIN / "mrtm-kb", "publish", *map(str, args), "--bus", d.team_bus,
             "--key", keys / "team.key", "--roster", keys / "roster.json",
             "--identity", keys / f"{identity}.id"],
            capture_output=True, text=True, timeout=60)

    secret = d.tmp / "operator.secret"
    generate_key(secret)
    drones = d.tmp / "drones.ttl"
    drones.write_text(DRONES)
    # a receptionist is no operator: refused before anything is sent
    refused = publish(drones, identity="tank")
    assert refused.returncode == 2 and "tank: its author is not an operator" in refused.stderr, \
        refused.stderr

    ui = d.processes.start(
        [VENV_BIN / "mrtm-guide-interface", "--bus", d.team_bus, "--key", keys / "team.key",
         "--roster", keys / "roster.json", "--identity", keys / "alice.id",
         "--operator-secret", secret, "--port", "0"],
        ready="guide interface on", name="guide-interface")
    ui_url = next(w for w in ui.output().split() if w.startswith("http://"))
    start_guide("cobot1", cores["cobot1"], "[research]",
                [{"id": "anna", "name": "Anna", "interests": ["research"]}])
    until(lambda: watch.has("cobot1") == {}, 20, "cobot1 saying it has no change yet")

    # cobot1 is on its way to the lab, the first stop, when both changes come
    added = publish(drones)
    assert added.returncode == 0, added.stdout + added.stderr
    assert "published alice#1: 1 item(s) described, 0 retired; taken by cobot1" in added.stdout
    # ... and the operator retires the vision group from the interface's content form
    retire_in_the_form(ui_url, secret, "vision_intro")
    assert watch.has("cobot1") == {"alice": 2}
    assert watch.told_by("cobot1") == [], "the changes came after the first stop was told"

    # cobot1 tells the new item, never the retired one
    until(lambda: "drone_cage" in watch.told_by("cobot1"), 90, "cobot1 telling the drone cage")
    assert watch.told_by("cobot1") == ["lab_intro", "drone_cage"]
    said = [m.group(3) for line in d.speech.output().splitlines()
            if (m := SAYS.search(line))]
    assert "The drone cage." in said and "The vision group." not in said, said

    # cobot2, started again with no file of its own, has both from cobot1
    start_guide("cobot2", cores["cobot2"], "[architecture]",
                [{"id": "carl", "name": "Carl", "interests": ["architecture"]}])
    until(lambda: watch.has("cobot2") == {"alice": 2}, 20, "cobot2 catching up")
    log = guides["cobot2"].output()
    assert "content change alice#1: 1 item(s) described (drone_cage)" in log, log[-2000:]
    assert "content change alice#2: 0 item(s) described (), 1 retired (vision_intro)" in log
    watcher.close()
