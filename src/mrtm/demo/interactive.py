"""``launch_scripts/receptionist``: play the visitor at Tank's keyboard, as in the paper,
against running robots (two CoBots with their tour guides, the directory, Tank).

Answer Tank's questions; a visitor who takes a tour is handed to the guide that holds it
(the desk registers them) and meets it, one who accepts an escort is met at the elevator. The Robot Guide Interface is
relayed to this machine's loopback (``--host-port``), for the user's own browser. Ctrl-D
ends the session and stops every robot; the logs stay in the output folder (what went
wrong at the desk: logs/desk.log).
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from mrtm.demo.day import load_day
from mrtm.demo.run import TANK_BUS, TEAM_BUS
from mrtm.demo.world import BIN, World
from mrtm.paths import ROOT
from mrtm.launch.hostrelay import relay_to_parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="receptionist", description=__doc__.splitlines()[0])
    parser.add_argument("--visitors", default=str(ROOT / "config" / "visitors.yaml"),
                        help="the guides (and their topics) to start")
    parser.add_argument("--out", default=str(ROOT / "results" / "reception"))
    parser.add_argument("--port", type=int, default=8080,
                        help="guide interface port inside the namespace")
    parser.add_argument("--host-port", type=int, default=8080,
                        help="the guide interface's port on this machine's loopback, relayed "
                             "into the namespace (the next free one if taken; 0: any)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    if os.environ.get("MRTM_ISOLATED") != "1":
        print("receptionist: run it through launch_scripts/receptionist", file=sys.stderr)
        return 2
    day = load_day(args.visitors)
    out = Path(args.out).resolve()
    shutil.rmtree(out, ignore_errors=True)
    (out / "logs").mkdir(parents=True)
    key = out / "team.key"          # the world makes the team's secrets there
    world = World(day, out, TEAM_BUS, TANK_BUS, key, args.port)
    topics = sorted({t for spec in day.guides.values() for t in spec["topics"]})
    print("starting the robots ...", flush=True)
    relay = None
    try:
        world.start(desk=False)               # the person's own desk, below
        url, relay = relay_to_parent(world.interface_url, args.host_port)
        print(f"robots up: tank, directory, {', '.join(day.guides)}.\nThe Robot Guide "
              f"Interface: open {url} in your browser and log in with the text of "
              f"{world.operator_secret}.\nYou are the visitor at Tank's desk; Ctrl-D "
              "ends the session.\n", flush=True)
        desk = subprocess.Popen([BIN / "mrtm-receptionist", world.tank_config,
                                 "--topics", ",".join(topics),
                                 "--log", out / "logs" / "desk.log"], env=world.env,
                                stdin=sys.stdin, stdout=subprocess.PIPE, text=True)
        for line in desk.stdout:
            if not line.startswith("OUTCOME:"):
                print(line, end="", flush=True)
                continue
            outcome = json.loads(line.split(":", 1)[1])
            if outcome.get("result") in ("tour_booked", "tour_joined"):
                who = outcome.get("name", "The visitor")   # (not named without consent)
                world.real[outcome["visitor"]] = who             # on the bus: a pseudonym
                print(f"({who} meets {outcome['robot']} at {outcome['meet']} and "
                      "joins the tour)", flush=True)
            elif outcome.get("result") == "escorted":
                world.escort_visitor(outcome)
                print(f"({outcome['name']} walks to the elevator; {outcome['robot']} takes "
                      f"them to {outcome['office']})", flush=True)
        desk.wait()
        time.sleep(2.0)                      # let the guides start and report
        for robot, status in sorted(world.latest.items()):
            group = ", ".join(world.real.get(p, p) for p in status.members)
            print(f"{robot}: group {group or '-'}; topic "
                  f"{status.topic or '-'}; {status.told} items told", flush=True)
    finally:
        if relay is not None:
            relay.close()
        world.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
