"""The processes of the demo day and the simulated visitors that walk through it."""
from __future__ import annotations

import dataclasses
import json
import logging
import os
import queue
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

from typing import Mapping

import yaml

from mrtm.bridge.config import derived_config
from mrtm.security.keys import generate_key
from mrtm.core.clock import SIM_EPOCH_ENV, SIM_SCALE_ENV
from mrtm.demo.day import Arrival, ContentEvent, Day
from mrtm.demo.operator import interface_api
from mrtm.evaluation.generator import SetConfig, generate_set
from mrtm.collab.status import GuideStatus
from mrtm.security.identity import READERS, make_team
from mrtm.wire.opener import open_team_bus
from mrtm.paths import ROOT, config_path
from mrtm.robot.building import START_PLACE, Building
from mrtm.launch import ManagedProcess, Roscore, start_cobot
from mrtm.launch.browser import CHROMIUM, chromium, log_in
from mrtm.teambus import channels
from mrtm.visitor_profile import REGISTERED
from mrtm.wire.listeners import TeamListener

__all__ = ["World", "WORLD_PARTS"]

#: The world's robots and tools on the team bus, besides the guides.
WORLD_PARTS = ("tank", "directory", "interface", "visitors", "recorder")

log = logging.getLogger("mrtm.demo")
#: How Tank says a return code.
_CODE = re.compile(r"Your return code is (\w{6}-\w)\.")
BIN = Path(sys.executable).parent
#: Real seconds every guide must stay idle (no topic, nothing new told) to end the day.
IDLE_TO_END_S = 4.0
#: Simulated seconds an escort waits for its visitor on the demo day (10 real seconds at
#: 120x): a loaded machine may take a real second or two to pass the visitor's press on.
VISITOR_WAIT_S = 1200.0
#: Real seconds the desk may take with one visitor.
DESK_TIMEOUT_S = 60.0


class World:
    def __init__(self, day: Day, out: Path, team_bus: str | Mapping[str, str], tank_bus: str,
                 key: Path, port: int):
        """``team_bus``: one URL for every process (LCM), or one per robot and tool:
        ``WORLD_PARTS`` and the guides (Zenoh: mrtm.zenohbus.team.peer_urls)."""
        self.day, self.out, self.team_bus, self.tank_bus = day, out, team_bus, tank_bus
        self.key, self.port = key, port
        self.epoch = time.time()
        self.sim_env = {SIM_EPOCH_ENV: repr(self.epoch), SIM_SCALE_ENV: str(day.time_scale)}
        self.env = dict(os.environ, PYTHONUNBUFFERED="1", **self.sim_env)
        self.building = Building.from_yaml(config_path("building.yaml"))
        self.procs: list[ManagedProcess] = []
        self.cores: dict[str, Roscore] = {}
        self.latest: dict[str, GuideStatus] = {}
        self.history: list[tuple[float, GuideStatus]] = []
        self.outcomes: list[dict] = []
        self.transcript: list[str] = []
        self.admitted: list[str] = []             # the pseudonyms the desk handed to guides
        self.real: dict[str, str] = {}            # a pseudonym -> the visitor's id in the day
        self.escorts: dict[str, dict] = {}
        self.arrivals: dict[str, tuple[subprocess.Popen, threading.Lock]] = {}   # by robot
        self._threads: list[threading.Thread] = []
        self._lock = threading.Lock()
        self.opening = None
        self.desk: subprocess.Popen | None = None     # Tank's desk (start)
        self.codes: dict[str, str] = {}           # the day's visitor id -> their return code
        self.pids: dict[str, str] = {}            # the day's visitor id -> their pseudonym
        self.returning: list[tuple] = []  # (first id, pseudonym, at_min, heard before, when)
        self.changes: list[dict] = []             # the content changes published
        self.ended = float("inf")                 # when the day ended (summary)

    # -- time -------------------------------------------------------------------------
    def sim_now(self) -> float:
        return self.epoch + (time.time() - self.epoch) * self.day.time_scale

    def sim_minutes(self) -> float:
        return (self.sim_now() - self.opening) / 60.0

    # -- start-up ---------------------------------------------------------------------
    def bag(self, robot: str) -> Path:
        """The rosbag a CoBot of the day records (tf, pose, odometry, state, diagnostics,
        its guide's path), beside the team bus's log."""
        return self.out / f"{robot}.bag"

    def bus_of(self, part: str) -> str:
        """The team-bus URL of a robot or tool of the world."""
        return self.team_bus if isinstance(self.team_bus, str) else self.team_bus[part]

    def _config(self, name: str, robot: str, **extra) -> Path:
        # the team key seals visitors' data: an agent (the directory) is given none
        key = None if self.kinds[robot] not in READERS else str(self.key)
        return derived_config(name, self.out / "config", robot, self.tank_bus,
                              team_bus=self.bus_of(robot), team_key_file=key,
                              **self._identity(robot), **extra)

    def _identity(self, member: str) -> dict:
        """The files a member of the team signs as itself with (bridge config keys)."""
        return {"identity_file": str(self.key.parent / f"{member}.id"),
                "roster_file": str(self.key.parent / "roster.json")}

    def _make_team(self) -> None:
        """The day's team: its key, its authority, an identity per member, the roster
        granting each what it provides (the guides' CoBots speak for themselves too)."""
        members = {"tank": ("receptionist", ("Speech",)),
                   "directory": ("agent", ("Directory",)),
                   "interface": ("operator", ()), "visitors": ("agent", ())}   # listens
        for robot in self.day.guides:
            members[robot] = ("companion", ("Escort", "Navigation", "TourGuide", "Speech"))
        make_team(self.key.parent, members, "demo", overwrite=True)
        self.kinds = {name: kind for name, (kind, _) in members.items()}

    def _proc(self, argv, name, ready=None, timeout=20.0) -> ManagedProcess:
        p = ManagedProcess(argv, self.out / "logs" / f"{name}.log", env=self.env,
                           cwd=ROOT).start()
        self.procs.append(p)
        if ready:
            p.wait_for_output(ready, timeout)
        return p

    def start(self, desk: bool = True) -> None:
        """Every robot and tool of the day, and (``desk``) Tank's desk for its visitors."""
        self._make_team()
        content = self.out / "config" / "content.ttl"
        content.parent.mkdir(exist_ok=True)
        test_set = generate_set(SetConfig(offices_per_floor=10), seed=self.day.content_seed)
        content.write_text(dataclasses.replace(test_set, robots=[], participants={}).to_turtle())
        self.contents = test_set.contents
        answers = self.out / "config" / "answers.yaml"     # by name: the desk makes the ids
        names = {m["id"]: m.get("name", m["id"]) for a in self.day.arrivals for m in a.tour}
        answers.write_text(yaml.safe_dump({names.get(v, v): a
                                           for v, a in self.day.answers.items()}))
        log_file = self.out / "team_bus.lcmlog"
        if self.bus_of("recorder").startswith("zenoh:"):    # lcm-logger's log, from Zenoh
            self._proc([BIN / "mrtm-team", "--bus", self.bus_of("recorder"), "record",
                        log_file], "recorder", ready="recording")
        else:
            self._proc([BIN / "lcm-logger", f"--lcm-url={self.bus_of('recorder')}", "-q",
                        log_file], "lcm-logger")
        for i, (robot, spec) in enumerate(self.day.guides.items()):
            core = Roscore(self.out / "logs" / f"roscore-{robot}").start()
            self.cores[robot] = core
            cfg = self._config("cobot1", robot)
            # the first guide speaks through Tank, as the shipped cobot1.yaml has it: its
            # sentences (a visitor's name in them) cross the team bus, sealed
            if i > 0:
                data = yaml.safe_load(cfg.read_text())
                data["providers"]["Speech"] = {"ros": "behaviours"}
                cfg.write_text(yaml.safe_dump(data))
            topics = yaml.safe_dump(list(spec["topics"]), default_flow_style=True).strip()
            # roslaunch mrtm cobot.launch, recording the robot's bag beside the team bus's
            self.procs.append(start_cobot(
                core, robot, cfg, guide=True, speech=True, content=content, topics=topics,
                strategy=self.day.strategy, start_place=spec.get("start", START_PLACE),
                answers=answers, bag=self.bag(robot),
                params={"tour_guide": {"exchange_on": self.day.exchange_on},
                        "behaviours": {"visitor_wait": VISITOR_WAIT_S}},
                services=["behaviours/Escort/escort", "behaviours/Speech/say",
                          "mrtm/Escort/escort", "tour_guide/report"],
                log_dir=self.out / "logs", env=self.sim_env, timeout=60))
            self._visitors_of(robot, core)
        self._proc([BIN / "mrtm-lcm", self._config("directory_agent", "directory")],
                   "directory", ready="mrtm-lcm directory")
        self.tank_config = self._config("tank", "tank")
        self._proc([BIN / "mrtm-lcm-speech", "--bus", self.tank_bus, "--prefix",
                    channels.TANK_PREFIX, "--config", self.tank_config],   # opens sentences
                   "tank-speech", ready="up on")
        self._proc([BIN / "mrtm-lcm", self.tank_config], "tank-mrtm", ready="mrtm-lcm tank")
        if desk:
            self.desk = self._desk()
        self.operator_secret = self.out / "operator.key"
        generate_key(self.operator_secret, overwrite=True)
        ui = self._proc([BIN / "mrtm-guide-interface", "--bus", self.bus_of("interface"),
                         "--key", self.key, "--identity", self._identity("interface")[
                             "identity_file"], "--roster", self._identity("interface")[
                             "roster_file"],
                         "--operator-secret", self.operator_secret, "--port", str(self.port)],
                        "guide-interface", ready="guide interface on")
        self.interface_url = next(w for w in ui.output().split() if w.startswith("http://"))
        self.bus = open_team_bus(self.bus_of("visitors"), "visitors", None,   # an agent
                                 **self._identity("visitors"))
        self.team = TeamListener(self.bus.transport, me="visitors", status=True,
                                 on_status=self._on_status, sealer=self.bus.sealer)
        self.team.probe()
        self.team.wait_for({"tank", "directory", *self.day.guides}, timeout=30)
        # and every guide heard from: the visitors' commands to it reach it (on Zenoh a
        # link to each guide's own process comes up a moment after its MRTM's)
        end = time.monotonic() + 30
        while not set(self.day.guides) <= set(self.team.statuses()):
            if time.monotonic() > end:
                raise TimeoutError(f"no status from the guides "
                                   f"{sorted(set(self.day.guides) - set(self.team.statuses()))}")
            time.sleep(0.1)
        self.opening = self.sim_now()

    def _on_status(self, s: GuideStatus) -> None:
        with self._lock:
            self.latest[s.robot] = s
            self.history.append((self.sim_minutes() if self.opening else 0.0, s))

    # -- the day ----------------------------------------------------------------------
    def play(self, deadline: float) -> None:
        events = sorted([*self.day.arrivals, *self.day.changes], key=lambda e: e.at_min)
        for event in events:
            while self.sim_minutes() < event.at_min and time.monotonic() < deadline:
                time.sleep(0.05)
            if time.monotonic() >= deadline:
                log.warning("the day ran out of time before every arrival")
                break
            if isinstance(event, ContentEvent):
                self._publish(event)
            elif event.leaves:
                self._leave(event.leaves)
            elif event.visitor:
                self._visit(event)
            else:
                self._tour(event)
        for t in self._threads:
            t.join(max(0.0, deadline - time.monotonic()))
        self._wait_idle(deadline)

    def _desk(self) -> subprocess.Popen:
        """Tank's receptionist for the day: visitors come to it one at a time (on its
        stdin), its transcript and outcomes go to ``self.lines``."""
        desk = subprocess.Popen([BIN / "mrtm-receptionist", self.tank_config, "--script", "-",
                                 "--log", self.out / "logs" / "desk.log"], env=self.env,
                                cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                text=True)
        self.lines: queue.Queue[str | None] = queue.Queue()

        def read():
            for line in desk.stdout:
                self.lines.put(line.rstrip("\n"))
            self.lines.put(None)
        threading.Thread(target=read, daemon=True, name="desk").start()
        return desk

    def _reception(self, visitor: dict) -> dict:
        """The visitor at Tank's desk: what was said, and the outcome."""
        self.desk.stdin.write(json.dumps(visitor) + "\n")
        self.desk.stdin.flush()
        outcome, end = None, time.monotonic() + DESK_TIMEOUT_S
        while outcome is None:
            try:
                line = self.lines.get(timeout=max(0.1, end - time.monotonic()))
            except queue.Empty:
                line = None
            if line is None:
                raise RuntimeError(f"the receptionist failed with {visitor.get('name')}: see "
                                   f"{self.out / 'logs' / 'desk.log'}")
            if line.startswith("OUTCOME:"):
                outcome = json.loads(line.split(":", 1)[1])
            else:
                self.transcript.append(line)
        outcome.setdefault("name", visitor.get("name"))   # (the visitor the day sent)
        outcome["at_min"] = round(self.sim_minutes(), 1)
        self.outcomes.append(outcome)
        log.info("min %5.1f  reception: %s", self.sim_minutes(),
                 {k: outcome.get(k) for k in ("name", "result", "robot", "office", "meet")})
        return outcome

    def _visit(self, arrival: Arrival) -> None:
        outcome = self._reception(arrival.visitor)
        if outcome["result"] == "escorted":
            self.escort_visitor(outcome)

    def _visitors_of(self, robot: str, core: Roscore) -> None:
        """The screen the day's visitors press on ``robot`` (mrtm.demo.arrivals)."""
        with open(self.out / "logs" / f"{robot}-arrivals.log", "w") as err:
            proc = subprocess.Popen([sys.executable, "-m", "mrtm.demo.arrivals", robot],
                                    env=dict(core.env, PYTHONUNBUFFERED="1"), cwd=ROOT,
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=err,
                                    text=True)
        if proc.stdout.readline().strip() != "ready":
            proc.kill()
            raise RuntimeError(f"the visitors' screen of {robot} did not start (see "
                               f"{robot}-arrivals.log)")
        self.arrivals[robot] = (proc, threading.Lock())

    def _walk_to_escort(self, outcome: dict) -> None:
        """The visitor reaches the elevator area, tells the robot, and is led to the room."""
        robot, task = outcome["robot"], outcome["task"]
        core = self.cores[robot]
        self.escorts[task] = {"robot": robot, "delivered": False}
        end = time.monotonic() + 60
        proc, lock = self.arrivals[robot]
        with lock:                        # one visitor at a time at a robot's screen
            proc.stdin.write(task + "\n")
            proc.stdin.flush()
            answer = proc.stdout.readline().strip()
        if answer == f"ok {task}":
            log.info("min %5.1f  %s met %s at the elevator", self.sim_minutes(),
                     outcome["name"], robot)
        else:
            log.warning("%s never met %s: %s", outcome["name"], robot, answer or "no answer")
        while time.monotonic() < end:
            state = subprocess.run(["rostopic", "echo", "-n", "1", f"/{robot}/behaviours/state"],
                                   env=core.env, capture_output=True, text=True, timeout=30)
            if task not in state.stdout:
                self.escorts[task]["delivered"] = True
                log.info("min %5.1f  %s led %s to %s", self.sim_minutes(), robot,
                         outcome["name"], outcome["office"])
                return
            time.sleep(0.5)

    def _tour(self, arrival: Arrival) -> None:
        """A group at the desk, one after the other: the first books a tour (unless they
        say they join one: a late visitor), the others join it; the desk hands each to the
        guide."""
        for i, m in enumerate(arrival.tour):
            said = len(self.transcript)
            outcome = self._reception({
                "name": m.get("name", m["id"]), "wants": "tour", "join": m.get("join", i > 0),
                "interests": list(m.get("interests", ())), "consent": m.get("consent", True),
                # a returning visitor gives the code they were told; others press Enter
                "return_code": self.codes.get(m.get("returns"), ""),
                "remember": "yes" if m.get("remember") else "no",
                **{k: m[k] for k in REGISTERED if k in m and k not in ("name", "interests")}})
            code = next((c.group(1) for line in self.transcript[said:]
                         if (c := _CODE.search(line))), None)
            if code:
                self.codes[m["id"]] = code
            if outcome["result"] in ("tour_booked", "tour_joined"):
                self.pids.setdefault(m["id"], outcome["visitor"])
                self.admitted.append(outcome["visitor"])
                self.real.setdefault(outcome["visitor"], m.get("returns") or m["id"])
                if m.get("returns"):
                    self.returning.append((m["returns"], outcome["visitor"], outcome["at_min"],
                                           outcome.get("heard_before", 0), time.time()))
            else:
                log.warning("%s got no guide (%s)", m["id"], outcome["result"])
        log.info("min %5.1f  %d visitors at the desk for a tour", self.sim_minutes(),
                 len(arrival.tour))

    def _leave(self, visitor: str) -> None:
        """The day's ``visitor`` leaves the group that holds them (an operator removes them
        in the interface)."""
        pid = self.pids.get(visitor)
        held = lambda: [r for r, st in self.team.statuses().items()   # noqa: E731
                        if pid in (*st.members, *st.joining)]
        for robot in held():
            self._api("/api/command", {"robot": robot, "command": "remove",
                                       "participant": {"id": pid}})
        end = time.monotonic() + 15
        while held() and time.monotonic() < end:
            time.sleep(0.2)
        log.info("min %5.1f  %s left the tour", self.sim_minutes(), visitor)

    def _publish(self, event: ContentEvent) -> None:
        """An operator's content change, from the Robot Guide Interface's form."""
        body = {"retire": list(event.retire), **({"item": event.item} if event.item else {})}
        status, answer = self._api("/api/content", body)
        done = {"at_min": round(self.sim_minutes(), 1), "status": status,
                "item": (event.item or {}).get("id", ""), "retired": list(event.retire),
                "utime": int(time.time() * 1e6), **answer}
        self.changes.append(done)
        log.info("min %5.1f  content change: %s", self.sim_minutes(),
                 answer.get("text") or answer.get("error"))

    def _api(self, path: str, body=None) -> tuple[int, dict]:
        return interface_api(self.interface_url, self.operator_secret, path, body)

    def escort_visitor(self, outcome: dict) -> threading.Thread:
        """The escorted visitor walks to the meeting place (in the background)."""
        t = threading.Thread(target=self._walk_to_escort, args=(outcome,), daemon=True)
        t.start()
        self._threads.append(t)
        return t

    def _wait_idle(self, deadline: float) -> None:
        """Until every guide has had nothing left to tell for IDLE_TO_END_S."""
        idle_since, last = None, None
        while time.monotonic() < deadline:
            with self._lock:
                snap = {r: (s.topic, s.told, s.members) for r, s in self.latest.items()}
            busy = any(topic for topic, _, _ in snap.values()) or snap != last or \
                not all(e["delivered"] for e in self.escorts.values())
            last = snap
            if busy:
                idle_since = None
            elif idle_since is None:
                idle_since = time.monotonic()
            elif time.monotonic() - idle_since >= IDLE_TO_END_S:
                return
            time.sleep(0.5)
        log.warning("the day's time ran out with guides still touring")

    # -- results ----------------------------------------------------------------------
    def summary(self) -> dict:
        time.sleep(1.5)                  # one more status from every guide
        self.ended = time.time()         # the day's end (the robots stop after it)
        with self._lock:
            latest = dict(self.latest)
        real = lambda pid: self.real.get(pid, pid)      # noqa: E731 - the day's names back
        # a visitor joining (admitted, not yet known to every guide) is with their guide
        groups = {r: tuple(real(p) for p in (*s.members, *s.joining))
                  for r, s in latest.items()}
        where: dict[str, list[str]] = {}
        for robot, members in groups.items():
            for pid in members:
                where.setdefault(pid, []).append(robot)
        lost = [real(p) for p in self.admitted if real(p) not in where]
        dup = [p for p, robots in where.items() if len(robots) > 1]
        cover = [m.coverage for s in latest.values() for m in s.group]
        r = [o["result"] for o in self.outcomes]
        return {
            "visitors": self.day.visitors, "escorted": sum(
                1 for o in self.outcomes if o["result"] == "escorted"
                and self.escorts.get(o["task"], {}).get("delivered")),
            "escorts_declined": r.count("declined"), "toured": len(self.admitted),
            "robots": ["tank", *sorted(self.day.guides)],
            "coverage": round(sum(cover) / len(cover), 4) if cover else 0.0,
            "transfers": sum(s.transfers_in for s in latest.values()),
            "participants_lost": len(lost), "participants_duplicated": len(dup),
            "lost": lost, "duplicated": dup,
            "groups": {robot: list(m) for robot, m in groups.items()},
            "coverage_by_participant": {real(m.id): round(m.coverage, 4)
                                        for s in latest.values() for m in s.group},
            "told": {robot: s.told for robot, s in latest.items()},
            "reception": self.outcomes,
            "simulated_minutes": round(self.sim_minutes(), 1),
            "time_scale": self.day.time_scale,
        }

    def followups(self) -> dict:
        """The returning visitors and the content changes of the day, from the team bus's
        log (``mrtm.demo.report.followups``)."""
        from mrtm.demo.report import followups
        return followups(self.out / "team_bus.lcmlog", self._identity("tank")["roster_file"],
                         self.key, self.returning, self.changes, self.ended)

    def bus_log_summary(self) -> dict:
        from mrtm.wire.logs import log_opener, read_team_log
        log_path = self.out / "team_bus.lcmlog"
        opener = log_opener(self._identity("tank")["roster_file"])
        n = size = undecoded = 0
        kinds: dict[str, int] = {}
        for event in read_team_log(log_path, opener):
            n += 1
            size += event.size
            if event.kind is None:
                undecoded += 1
            else:
                kinds[event.kind] = kinds.get(event.kind, 0) + 1
        return {"messages": n, "bytes": size, "log": str(log_path), "undecoded": undecoded,
                "kinds": kinds}

    def screenshot(self, path: Path) -> None:
        """The Robot Guide Interface as the day ends, logged in as an operator (skipped
        without chromium)."""
        if not CHROMIUM.exists():
            return
        try:
            browser = chromium(size=(1280, 1000))
            try:
                log_in(browser, self.interface_url, self.operator_secret)
                time.sleep(2.0)
                browser.save_screenshot(str(path))
            finally:
                browser.quit()
        except Exception as exc:  # a missing browser must not lose the day's results
            log.warning("no screenshot of the guide interface: %s", exc)

    def stop(self) -> None:
        desk = self.desk
        if desk is not None:
            desk.stdin.close()            # the day is over: the desk ends
            try:
                desk.wait(10)
            except subprocess.TimeoutExpired:
                desk.kill()
        if getattr(self, "bus", None) is not None:
            self.bus.close()
        for proc, _ in self.arrivals.values():
            proc.stdin.close()
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                proc.kill()
        for p in reversed(self.procs):
            p.stop()
        for core in self.cores.values():
            core.stop()

