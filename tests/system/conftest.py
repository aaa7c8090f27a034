"""A deployment on one machine: CoBots (ROS nodes), Tank (LCM processes), a directory
agent, on an isolated team bus; every part a real process."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
import yaml

from mrtm.bridge.config import derived_config
from mrtm.security.identity import make_team
from mrtm.security.keys import generate_key
from mrtm.launch import Roscore, start_cobot, unique_lcm_url
from mrtm.launch.processes import stop_all
from mrtm.launch.team import TeamWatcher

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = ROOT / ".venv" / "bin"
#: Short leases keep the failure tests quick; the shipped configs use 6 s.
TEST_TIMING = {"lease_s": 3.0, "announce_period_s": 1.0, "ack_timeout_s": 0.5}


class Deployment:
    def __init__(self, tmp_path, roscore, nodes, processes, team_bus):
        self.tmp = tmp_path
        self.roscore = roscore
        self.nodes = nodes
        self.processes = processes
        self.team_bus = team_bus
        self.tank_bus = unique_lcm_url()
        self.key_file = tmp_path / "team.key"
        generate_key(self.key_file)
        self.watcher = TeamWatcher(team_bus, str(self.key_file))
        self.cores = []
        self.launched = []
        self.speech = None

    def config(self, name: str, robot: str | None = None, **override) -> Path:
        return derived_config(name, self.tmp, robot, self.tank_bus, **{
            **TEST_TIMING, "team_bus": self.team_bus, "team_key_file": str(self.key_file),
            **override})

    def under_roster(self, members: dict, team: str) -> Path:
        """From now on every config signs as its robot, under a team roster of ``members``
        (name -> (kind, interfaces)) made in ``tmp/team``; an agent (the directory) holds
        no team key. The folder of the team's files."""
        keys = self.tmp / "team"
        make_team(keys, members, team)
        self.key_file = keys / "team.key"
        base = self.config

        def config(name, robot=None, **override):
            member = robot or {"tank": "tank", "directory_agent": "directory"}.get(name, name)
            reader = members[member][0] != "agent"
            return base(name, robot, team_key_file=str(self.key_file) if reader else None,
                        identity_file=str(keys / f"{member}.id"),
                        roster_file=str(keys / "roster.json"), **override)
        self.config = config
        return keys

    def own_roscore(self) -> Roscore:
        core = Roscore(self.tmp / f"roscore{len(self.cores)}").start()
        self.cores.append(core)
        return core

    def cobot(self, robot: str, core: Roscore | None = None, team_bus: str | None = None,
              services=("behaviours/Escort/escort", "mrtm/Escort/escort"),
              params: dict | None = None, languages: list[str] | None = None, **args):
        """The CoBot through ``roslaunch mrtm cobot.launch`` (on ``team_bus`` when given,
        else the team's): its simulated base, behaviours and MRTM, and with ``guide=True``
        its tour guide; ``args`` are the launch file's, ``params`` the nodes' private
        parameters that differ from config/cobot_params.yaml, ``languages`` what it speaks
        when not cobot1's."""
        cfg = self.config("cobot1", robot, **({"team_bus": team_bus} if team_bus else {}),
                          **({"languages": languages} if languages else {}))
        proc = start_cobot(core or self.roscore, robot, cfg, services=services,
                           params=params, log_dir=self.tmp / "nodes", **args)
        self.launched.append(proc)
        return proc

    def tank(self):
        self.speech = self.processes.start(
            [VENV_BIN / "mrtm-lcm-speech", "--bus", self.tank_bus, "--prefix", "TANK_",
             "--config", self.config("tank"),     # its team key opens sealed sentences
             "--echo"],                  # the tests read what Tank says
            ready="speech speech up", name="tank-speech")
        return self.processes.start(
            [self.processes.python, ROOT / "tests/helpers/no_ros.py", "mrtm.lcmbus.lcm_mrtm",
             self.config("tank")], ready="mrtm-lcm tank", name="tank-mrtm")

    def directory(self):
        return self.processes.start([VENV_BIN / "mrtm-lcm", self.config("directory_agent")],
                                    ready="mrtm-lcm directory", name="directory")

    def receptionist(self, visitors: list[dict], timeout: float = 60.0,
                     log: Path | None = None) -> list[dict]:
        script = self.tmp / "visitors.yaml"
        script.write_text(yaml.safe_dump({"visitors": visitors}))
        run = subprocess.run([self.processes.python, ROOT / "tests/helpers/no_ros.py",
                              "mrtm.desk.receptionist", self.config("tank"), "--script",
                              script, *(["--log", log] if log else [])],
                             capture_output=True, text=True, timeout=timeout)
        assert run.returncode == 0, run.stdout + run.stderr
        self.transcript = run.stdout
        return [json.loads(line.split(":", 1)[1]) for line in run.stdout.splitlines()
                if line.startswith("OUTCOME:")]

    def state(self, robot: str, core: Roscore | None = None) -> dict:
        """The robot's latched behaviours/state, as rostopic prints it."""
        core = core or self.roscore
        run = subprocess.run(["rostopic", "echo", "-n", "1", f"/{robot}/behaviours/state"],
                             env=core.env, capture_output=True, text=True, timeout=30)
        assert run.returncode == 0, run.stderr
        return yaml.safe_load(run.stdout.split("\n---")[0])

    def rosservice(self, robot: str, service: str, request: str,
                   core: Roscore | None = None) -> dict:
        """``rosservice call /ROBOT/SERVICE REQUEST``: the reply, as YAML."""
        core = core or self.roscore
        run = subprocess.run(["rosservice", "call", f"/{robot}/{service}", request],
                             env=core.env, capture_output=True, text=True, timeout=30)
        assert run.returncode == 0, run.stderr
        return yaml.safe_load(run.stdout)

    def close(self):
        self.watcher.close()
        stop_all(reversed(self.launched), grace=10)
        stop_all((core.process for core in self.cores), grace=10)


@pytest.fixture
def deployment(tmp_path, roscore, nodes, processes, lcm_url):
    d = Deployment(tmp_path, roscore, nodes, processes, lcm_url)
    yield d
    d.close()
