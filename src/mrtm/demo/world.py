"""The processes of the demo day and the simulated visitors that walk through it."""
from __future__ import annotations

import dataclasses
import json
import logging
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from typing import Mapping

import yaml

from mrtm.bridge.config import derived_config
from mrtm.teambus.keys import generate_key
from mrtm.core.clock import SIM_EPOCH_ENV, SIM_SCALE_ENV
from mrtm.demo.day import Arrival, Day
from mrtm.evaluation.generator import SetConfig, generate_set
from mrtm.teambus import collab_codec
from mrtm.collab.status import GuideCommand, GuideStatus, Member
from mrtm.teambus.privacy import pseudonym
from mrtm.tools.keygen import make_team
from mrtm.teambus.transports import open_team_bus, sealer_of
from mrtm.paths import ROOT, config_path
from mrtm.robot.building import Building
from mrtm.testing import ManagedProcess, Roscore, start_cobot
from mrtm.testing.browser import CHROMIUM, chromium, log_in
from mrtm.teambus import channels
from mrtm.teambus.listeners import TeamListener

__all__ = ["World", "WORLD_PARTS"]

#: The world's robots and tools on the team bus, besides the guides.
WORLD_PARTS = ("tank", "directory", "interface", "visitors", "recorder")

log = logging.getLogger("mrtm.demo")
BIN = Path(sys.executable).parent
#: Real seconds every guide must stay idle (no topic, nothing new told) to end the day.
IDLE_TO_END_S = 4.0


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
        self.admitted: list[str] = []
        self.pseudonyms: dict[str, str] = {}      # a visitor's id in the day -> on the bus
        self.real: dict[str, str] = {}
        self.escorts: dict[str, dict] = {}
        self._threads: list[threading.Thread] = []
        self._lock = threading.Lock()
        self.opening = None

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
        return derived_config(name, self.out / "config", robot, self.tank_bus,
                              team_bus=self.bus_of(robot), team_key_file=str(self.key),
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
                   "interface": ("operator", ()), "visitors": ("operator", ())}
        for robot in self.day.guides:
            members[robot] = ("companion", ("Escort", "Navigation", "TourGuide", "Speech"))
        make_team(self.key.parent, members, "demo", overwrite=True)

    def _proc(self, argv, name, ready=None, timeout=20.0) -> ManagedProcess:
        p = ManagedProcess(argv, self.out / "logs" / f"{name}.log", env=self.env,
                           cwd=ROOT).start()
        self.procs.append(p)
        if ready:
            p.wait_for_output(ready, timeout)
        return p

    def start(self) -> None:
        self._make_team()
        content = self.out / "config" / "content.ttl"
        content.parent.mkdir(exist_ok=True)
        test_set = generate_set(SetConfig(offices_per_floor=10), seed=self.day.content_seed)
        content.write_text(dataclasses.replace(test_set, robots=[], participants={}).to_turtle())
        self.contents = test_set.contents
        answers = self.out / "config" / "answers.yaml"
        answers.write_text(yaml.safe_dump({self.pseudonym(v): a
                                           for v, a in self.day.answers.items()}))
        log_file = self.out / "team_bus.lcmlog"
        if self.bus_of("recorder").startswith("zenoh:"):    # lcm-logger's log, from Zenoh
            self._proc([BIN / "mrtm-team", "--bus", self.bus_of("recorder"), "record",
                        log_file], "recorder", ready="recording")
        else:
            self._proc([BIN / "lcm-logger", f"--lcm-url={self.bus_of('recorder')}", "-q",
                        log_file], "lcm-logger")
        for robot, spec in self.day.guides.items():
            core = Roscore(self.out / "logs" / f"roscore-{robot}").start()
            self.cores[robot] = core
            cfg = self._config("cobot1", robot)
            data = yaml.safe_load(cfg.read_text())
            data["providers"]["Speech"] = {"ros": "behaviours"}
            cfg.write_text(yaml.safe_dump(data))
            topics = yaml.safe_dump(list(spec["topics"]), default_flow_style=True).strip()
            # roslaunch mrtm cobot.launch, recording the robot's bag beside the team bus's
            self.procs.append(start_cobot(
                core, robot, cfg, guide=True, speech=True, content=content, topics=topics,
                strategy=self.day.strategy, start_place=spec.get("start", "Elevator-1"),
                answers=answers, bag=self.bag(robot),
                params={"tour_guide": {"exchange_on": self.day.exchange_on}},
                services=["behaviours/Escort/escort", "behaviours/Speech/say",
                          "mrtm/Escort/escort", "tour_guide/report"],
                log_dir=self.out / "logs", env=self.sim_env, timeout=60))
        self._proc([BIN / "mrtm-lcm", self._config("directory_agent", "directory")],
                   "directory", ready="mrtm-lcm directory")
        self._proc([BIN / "mrtm-lcm-speech", "--bus", self.tank_bus, "--prefix", "TANK_"],
                   "tank-speech", ready="up on")
        self.tank_config = self._config("tank", "tank")
        self._proc([BIN / "mrtm-lcm", self.tank_config], "tank-mrtm", ready="mrtm-lcm tank")
        self.operator_secret = self.out / "operator.key"
        generate_key(self.operator_secret, overwrite=True)
        ui = self._proc([BIN / "mrtm-guide-interface", "--bus", self.bus_of("interface"),
                         "--key", self.key, "--identity", self._identity("interface")[
                             "identity_file"], "--roster", self._identity("interface")[
                             "roster_file"],
                         "--operator-secret", self.operator_secret, "--port", str(self.port)],
                        "guide-interface", ready="guide interface on")
        self.interface_url = next(w for w in ui.output().split() if w.startswith("http://"))
        self.bus = open_team_bus(self.bus_of("visitors"), "visitors", str(self.key),
                                 **self._identity("visitors"))
        self.team = TeamListener(self.bus, me="visitors", status=True,
                                 on_status=self._on_status)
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
        for arrival in self.day.arrivals:
            while self.sim_minutes() < arrival.at_min and time.monotonic() < deadline:
                time.sleep(0.05)
            if time.monotonic() >= deadline:
                log.warning("the day ran out of time before every arrival")
                break
            if arrival.visitor:
                self._visit(arrival)
            else:
                self._tour(arrival)
        for t in self._threads:
            t.join(max(0.0, deadline - time.monotonic()))
        self._wait_idle(deadline)

    def _reception(self, visitor: dict) -> dict:
        script = self.out / "config" / f"desk-{visitor.get('id', 'group')}.yaml"
        script.write_text(yaml.safe_dump({"visitors": [visitor]}))
        run = subprocess.run([BIN / "mrtm-receptionist", self.tank_config, "--script", script],
                             env=self.env, capture_output=True, text=True, timeout=60)
        self.transcript += run.stdout.splitlines()
        outcome = next((json.loads(line.split(":", 1)[1]) for line in run.stdout.splitlines()
                        if line.startswith("OUTCOME:")), None)
        if run.returncode != 0 or outcome is None:
            raise RuntimeError(f"the receptionist failed: {run.stdout}{run.stderr}")
        outcome["at_min"] = round(self.sim_minutes(), 1)
        self.outcomes.append(outcome)
        log.info("min %5.1f  reception: %s", self.sim_minutes(),
                 {k: outcome.get(k) for k in ("name", "result", "robot", "office", "meet")})
        return outcome

    def _visit(self, arrival: Arrival) -> None:
        outcome = self._reception(arrival.visitor)
        if outcome["result"] == "escorted":
            self.escort_visitor(outcome)

    def _walk_to_escort(self, outcome: dict) -> None:
        """The visitor reaches the elevator area, tells the robot, and is led to the room."""
        robot, task = outcome["robot"], outcome["task"]
        core = self.cores[robot]
        self.escorts[task] = {"robot": robot, "delivered": False}
        end = time.monotonic() + 60
        while time.monotonic() < end:
            run = subprocess.run(["rosservice", "call", f"/{robot}/behaviours/visitor_arrived",
                                  f"taskId: '{task}'"], env=core.env, capture_output=True,
                                 text=True, timeout=30)
            if "success: True" in run.stdout:
                log.info("min %5.1f  %s met %s at the elevator", self.sim_minutes(),
                         outcome["name"], robot)
                break
            time.sleep(0.5)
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
        leader = arrival.tour[0]
        outcome = self._reception({"name": leader.get("name", leader["id"]), "wants": "tour",
                                   "interests": list(leader.get("interests", ())),
                                   "consent": leader.get("consent", True)})
        if outcome["result"] != "tour_booked":
            log.warning("no guide for the group of %s", leader["id"])
            return
        robot = outcome["robot"]
        for m in arrival.tour:          # they meet the guide and join its group
            consent = m.get("consent", True)     # without it: the interests only
            profile = [str(m.get(k, "")) if consent else "" for k in ("name", "age", "origin",
                                                                      "city")]
            self.admit(robot, Member(self.pseudonym(m["id"]), *profile,
                                     tuple(m.get("interests", ())), consent=consent))
        log.info("min %5.1f  %d visitors joined %s", self.sim_minutes(), len(arrival.tour), robot)

    def pseudonym(self, visitor: str) -> str:
        """The pseudonymous id a visitor of the day travels as on the team bus."""
        if visitor not in self.pseudonyms:
            self.pseudonyms[visitor] = pid = pseudonym()
            self.real[pid] = visitor
        return self.pseudonyms[visitor]

    def admit(self, robot: str, member: Member) -> None:
        """A visitor meets their guide and joins its group."""
        self.bus.publish(channels.command(robot), collab_codec.encode_command(
            GuideCommand(robot, "admit", member, (), f"desk-{member.id}"),
            sealer_of(self.bus)))
        self.admitted.append(member.id)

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
        with self._lock:
            latest = dict(self.latest)
        real = lambda pid: self.real.get(pid, pid)      # noqa: E731 - the day's names back
        groups = {r: tuple(real(p) for p in s.members) for r, s in latest.items()}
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

    def bus_log_summary(self) -> dict:
        import lcm
        from mrtm.teambus.identity import RobotScheme, RosterHolder, load_roster
        from mrtm.teambus.signing import EnvelopeCodec
        from mrtm.teambus.decoders import decode_message
        log_path = self.out / "team_bus.lcmlog"
        opener = EnvelopeCodec(RobotScheme(RosterHolder(load_roster(
            self._identity("tank")["roster_file"])), None))
        n = size = undecoded = 0
        kinds: dict[str, int] = {}
        for event in lcm.EventLog(str(log_path), "r"):
            if event.channel == "LCM_SELF_TEST":
                continue
            n += 1
            size += len(event.data)
            try:
                payload = opener.open(event.channel, event.data).payload
                kind = decode_message(event.channel, payload)[0]
            except ValueError:
                undecoded += 1
                continue
            kinds[kind] = kinds.get(kind, 0) + 1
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
        if getattr(self, "bus", None) is not None:
            self.bus.close()
        for p in reversed(self.procs):
            p.stop()
        for core in self.cores.values():
            core.stop()
