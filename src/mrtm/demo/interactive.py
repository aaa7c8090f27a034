"""``launch_scripts/receptionist``: play the visitor at Tank's keyboard, as in the paper,
against running robots (two CoBots with their tour guides, the directory, Tank).

Answer Tank's questions; a visitor who takes a tour then meets the guide and joins its
group, one who accepts an escort is met at the elevator. Ctrl-D ends the session and
stops every robot; the logs stay in the output folder.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from mrtm.teambus.keys import generate_key
from mrtm.demo.day import load_day
from mrtm.demo.run import TANK_BUS, TEAM_BUS
from mrtm.demo.world import BIN, World
from mrtm.collab.status import Member
from mrtm.paths import ROOT


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="receptionist", description=__doc__.splitlines()[0])
    parser.add_argument("--visitors", default=str(ROOT / "config" / "visitors.yaml"),
                        help="the guides (and their topics) to start")
    parser.add_argument("--out", default=str(ROOT / "results" / "reception"))
    parser.add_argument("--port", type=int, default=8080, help="guide interface port")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    if os.environ.get("MRTM_ISOLATED") != "1":
        print("receptionist: run it through launch_scripts/receptionist", file=sys.stderr)
        return 2
    day = load_day(args.visitors)
    out = Path(args.out).resolve()
    shutil.rmtree(out, ignore_errors=True)
    (out / "logs").mkdir(parents=True)
    key = out / "team.key"
    generate_key(key)
    world = World(day, out, TEAM_BUS, TANK_BUS, key, args.port)
    print("starting the robots ...", flush=True)
    try:
        world.start()
        print(f"robots up: tank, directory, {', '.join(day.guides)}; the guide interface "
              f"is at {world.interface_url} (inside this session's network namespace; "
              f"operators log in with the secret in {world.operator_secret})\n",
              flush=True)
        desk = subprocess.Popen([BIN / "mrtm-receptionist", world.tank_config], env=world.env,
                                stdin=sys.stdin, stdout=subprocess.PIPE, text=True)
        for line in desk.stdout:
            if not line.startswith("OUTCOME:"):
                print(line, end="", flush=True)
                continue
            outcome = json.loads(line.split(":", 1)[1])
            if outcome.get("result") == "tour_booked":
                pid = re.sub(r"[^A-Za-z0-9_-]", "", outcome["name"].lower()) or "visitor"
                world.admit(outcome["robot"], Member(pid, outcome["name"],
                                                     interests=tuple(outcome["interests"])))
                print(f"({outcome['name']} meets {outcome['robot']} at {outcome['meet']} and "
                      "joins the tour)", flush=True)
            elif outcome.get("result") == "escorted":
                world.escort_visitor(outcome)
                print(f"({outcome['name']} walks to the elevator; {outcome['robot']} takes "
                      f"them to {outcome['office']})", flush=True)
        desk.wait()
        time.sleep(2.0)                      # let the guides start and report
        for robot, status in sorted(world.latest.items()):
            print(f"{robot}: group {', '.join(status.members) or '-'}; topic "
                  f"{status.topic or '-'}; {status.told} items told", flush=True)
    finally:
        world.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
