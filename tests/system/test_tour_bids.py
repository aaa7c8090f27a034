"""Bids, every part a real process: three free guides quote for a group interested in
research; cobot1 is nearest (and first free by id) but knows only architecture, cobot2
knows research but waits on floor 7, cobot3 knows research and is near too, but its
behaviours node is stopped (SIGSTOP: its MRTM and tour guide still run) and never answers. Tank's MRTM asks all three at once, is
back by the quote's deadline without cobot3, and the desk books cobot2 (coverage first);
with the wait rule, the nearer cobot1 wins."""
import os
import signal
import time
from pathlib import Path

import yaml

from mrtm.bridge.config import load_config
from mrtm.launch import unique_lcm_url
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport
from tests_support import until

ROOT = Path(__file__).resolve().parents[2]
CONTENT = Path(__file__).with_name("spanish_tour.ttl")
SERVICES = ["tour_guide/TourGuide/quote", "mrtm/TourGuide/startTour"]
VISITOR = {"name": "Rhea", "wants": "tour", "interests": "research", "consent": "no"}


def _ask(config, window):
    """A Tank app's quote through Tank's MRTM: the reply and the seconds it took."""
    cfg = load_config(config)
    transport = LcmTransport(cfg.local_bus)
    try:
        client = LocalClient(RpcEndpoint(transport, "bids-test", prefix=cfg.local_prefix),
                             cfg.robot, cfg.ack_timeout_s, deadlines=cfg.deadline)
        t0 = time.monotonic()
        got = client.call("TourGuide", "quote", window)
        return got, time.monotonic() - t0
    finally:
        transport.close()


def test_the_guide_with_the_content_wins_and_a_silent_one_does_not_delay_it(deployment):
    d = deployment
    d.cobot("cobot1", guide=True, content=CONTENT, topics="[architecture]",
            start_place="Elevator-1", services=SERVICES)
    d.cobot("cobot2", guide=True, content=CONTENT, topics="[research, people]",
            start_place="Elevator-7", services=SERVICES)
    cobot3 = d.cobot("cobot3", guide=True, content=CONTENT, topics="[research, people]",
                     start_place="Elevator-1", services=SERVICES)
    d.tank()
    d.watcher.wait_for({"cobot1", "cobot2", "cobot3", "tank"})
    now = time.time()
    window = {"startPlace": "Elevator-1", "start": now, "end": now + 3600,
              "interests": "research", "language": "en"}
    # all three answering: cobot3 wins (all of research, as cobot2, and nearer)
    got, _ = _ask(d.config("tank"), window)
    assert got["guide"] == "cobot3" and got["coverage"] == 1000, got

    os.kill(cobot3.node("behaviours"), signal.SIGSTOP)
    try:
        got, took = _ask(d.config("tank"), window)
        assert got["guide"] == "cobot2" and got["coverage"] == 1000, got
        assert got["arrival"] > now + 20           # it comes from floor 7
        print(f"quote with cobot3 silent: {took:.3f} s")
        assert took < 1.0 + 0.5, took              # the quote's deadline, not cobot3's silence

        # another receptionist on the team, its MRTM ranking by the wait rule: the nearer
        tank = yaml.safe_load(d.config("tank").read_text())
        wait_first = d.tmp / "tank2.yaml"
        wait_first.write_text(yaml.safe_dump({**tank, "robot": "tank2", "local_bus":
                                              unique_lcm_url(), "bids": {"rule": "wait"}}))
        d.processes.start([d.processes.python, ROOT / "tests/helpers/no_ros.py",
                           "mrtm.lcmbus.lcm_mrtm", wait_first], ready="mrtm-lcm tank2",
                          name="tank2-mrtm")
        d.watcher.wait_for({"tank2"})
        got, _ = _ask(wait_first, window)
        assert got["guide"] == "cobot1" and got["coverage"] == 0, got

        # the desk, on Tank's rule (coverage first), books the guide with the content
        rhea, = d.receptionist([VISITOR], timeout=90, log=d.tmp / "desk.log")
        assert rhea["result"] == "tour_booked", (rhea, (d.tmp / "desk.log").read_text())
        assert rhea["robot"] == "cobot2" and rhea["booked_by"] == "bids", rhea
        until(lambda: d.state("cobot2")["task_ids"] == [rhea["task"]], 10,
              "cobot2 holding Rhea's tour")
        assert d.state("cobot1")["task_ids"] == []
    finally:
        os.kill(cobot3.node("behaviours"), signal.SIGCONT)
