"""``make demo``: a day of reception and tours, every part a real process, in simulated
time that runs faster than real time; ends by itself and writes results/demo/.

Started (inside launch_scripts/isolated): a roscore per CoBot, on each CoBot its
behaviours, speech, MRTM and tour guide; Tank's MRTM and speech; the directory agent;
an lcm-logger on the team bus; the Robot Guide Interface. The day of
config/visitors.yaml is played at Tank's desk (one mrtm-receptionist for the day, the
visitors coming to it one at a time): visitors are told their office and escorted or not;
a group's first visitor books a tour guide, the others (and one who comes late) join that
tour, and the desk hands each to the guide (TourGuide.registerVisitor); the guides
exchange participants on the way. The guide interface is relayed to
the loopback of the network the demo was started from (``--host-port``); ``--stay``
keeps everything up after the day until Ctrl-C.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import signal
import sys
import threading
import time
from pathlib import Path

from mrtm.demo.day import load_day
from mrtm.demo.report import bag_summary, read_bag, write_report
from mrtm.demo.world import WORLD_PARTS, World
from mrtm.zenohbus.team import peer_urls
from mrtm.paths import ROOT
from mrtm.launch.hostrelay import relay_to_parent

log = logging.getLogger("mrtm.demo")

TEAM_BUS = "udpm://239.255.76.67:7667?ttl=0"
TANK_BUS = "udpm://239.255.76.68:7668?ttl=0"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-demo", description=__doc__.splitlines()[0])
    parser.add_argument("--visitors", default=str(ROOT / "config" / "visitors.yaml"))
    parser.add_argument("--out", default=str(ROOT / "results" / "demo"))
    parser.add_argument("--max-seconds", type=float, default=95.0,
                        help="real seconds the day may take at most (120 with start-up)")
    parser.add_argument("--port", type=int, default=8080, help="guide interface port")
    parser.add_argument("--team-bus", choices=("lcm", "zenoh"), default="lcm",
                        help="what carries the team bus: LCM multicast, or Zenoh peers (TCP)")
    parser.add_argument("--host-port", type=int, default=8080,
                        help="the guide interface's port on this machine's loopback, relayed "
                             "into the namespace (the next free one if taken; 0: any)")
    parser.add_argument("--rviz-shot", metavar="PNG",
                        help="take a picture of cobot1 in RViz (under Xvfb) while it tours")
    parser.add_argument("--stay", action="store_true",
                        help="keep the robots and the guide interface up after the day, "
                             "until Ctrl-C")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", datefmt="%H:%M:%S")
    if os.environ.get("MRTM_ISOLATED") != "1":
        print("mrtm-demo: run it through `make demo` (a private network namespace)",
              file=sys.stderr)
        return 2
    try:
        day = load_day(args.visitors)
    except (OSError, ValueError) as exc:
        print(f"mrtm-demo: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out).resolve()
    if out.exists():
        shutil.rmtree(out)
    (out / "logs").mkdir(parents=True)
    key = out / "team.key"          # the world makes the team's secrets there
    team_bus = TEAM_BUS if args.team_bus == "lcm" else peer_urls([*WORLD_PARTS, *day.guides])
    world = World(day, out, team_bus, TANK_BUS, key, args.port)
    t0 = time.monotonic()
    relay = None
    try:
        world.start()
        url, relay = relay_to_parent(world.interface_url, args.host_port)
        log.info("all robots up in %.1f s; the day begins (x%g)", time.monotonic() - t0,
                 day.time_scale)
        log.info("watch it at %s (log in with the text of %s)", url, world.operator_secret)
        shot = None
        if args.rviz_shot:
            from mrtm.demo.rviz import snapshot
            shot = threading.Thread(target=snapshot, args=(world, Path(args.rviz_shot)),
                                    daemon=True)
            shot.start()
        world.play(deadline=time.monotonic() + args.max_seconds)
        if shot is not None:
            shot.join(60)
        summary = world.summary()
        world.screenshot(out / "guide_interface.png")
        if args.stay:
            _stay(url)
    finally:
        if relay is not None:
            relay.close()
        world.stop()
    summary.update(world.followups())
    summary["team_bus"] = dict(world.bus_log_summary())
    summary["team_bus"]["log"] = _shown(summary["team_bus"]["log"])
    bags = {robot: (world.bag(robot), read_bag(world.bag(robot), robot, world.building))
            for robot in day.guides}
    summary["bags"] = {robot: dict(b, bag=_shown(b["bag"]))
                       for robot, b in bag_summary(bags).items()}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    write_report(out, summary, world.history, world.building, world.transcript, bags)
    print(_summary_text(summary, time.monotonic() - t0))
    return 0 if summary["participants_lost"] == 0 and summary["participants_duplicated"] == 0 \
        else 1


def _shown(path) -> str:
    """A path as summary.json gives it: relative to where the demo was run, when under it."""
    path = Path(path).resolve()
    return str(path.relative_to(Path.cwd())) if path.is_relative_to(Path.cwd()) else str(path)


def _stay(url: str) -> None:
    """Until Ctrl-C (or SIGTERM): the robots and the page stay up for a person to look."""
    log.info("the day is over; the robots and the guide interface stay up at %s until "
             "Ctrl-C (the results are written then)", url)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        while True:       # a blocking wait misses a signal that another thread took
            time.sleep(0.5)
    except KeyboardInterrupt:
        log.info("stopping the robots")


def _summary_text(s: dict, seconds: float) -> str:
    return (f"\nthe day is over ({seconds:.0f} s): {s['visitors']} visitors, {s['escorted']} "
            f"escorted, {s['escorts_declined']} declined an escort, {s['toured']} toured; "
            f"coverage {s['coverage']:.0%}, {s['transfers']} transfers, "
            f"{s['participants_lost']} lost, {s['participants_duplicated']} duplicated; "
            f"team bus {s['team_bus']['messages']} messages, {s['team_bus']['bytes']} bytes\n"
            f"results in {Path(s['team_bus']['log']).parent}/ (summary.json, report.html, "
            "team_bus.lcmlog)")


if __name__ == "__main__":
    sys.exit(main())
