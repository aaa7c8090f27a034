"""One call's deadline followed through every hop (mrtm.core.deadlines): a Tank app's
TourGuide.registerVisitor, through Tank's MRTM, the team bus and the CoBot's MRTM, into the
ROS request of its behaviour node, and on to the tour guide. The first caller sets it (its
config's per-method deadline), it travels as one absolute time, and each hop hands on its
own less one margin, on one clock: here a manual one that stands still while the hops run.
"""
from __future__ import annotations

import time

import pytest

from mrtm.behaviours.cobot import CobotBehaviours
from mrtm.bridge.config import parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.core.calls import Reply
from mrtm.core.clock import ManualClock, WallClock
from mrtm.core.deadlines import HOP_MARGIN_S
from mrtm.core.errors import Timeout
from mrtm.lcmbus.local import LocalClient
from mrtm.paths import config_path
from mrtm.robot.building import Building
from mrtm.ros.services import deadline_of, request_from_args
from mrtm.teambus import MemoryBus
from mrtm.wire import codec

BUS = "udpm://239.255.1.1:7000?ttl=0"
T0 = 1_800_000_000.0
BUILDING = Building.from_yaml(config_path("building.yaml"))


def _config(robot, kind, providers=(), **extra):
    return parse_config(dict(robot=robot, kind=kind, team_bus=BUS, lease_s=1.0,
                             announce_period_s=0.2, ack_timeout_s=0.3,
                             providers={p: {"builtin": "directory"} for p in providers},
                             **extra), f"{robot}.yaml")


def _tap(bus, pattern, seen):
    """What the requests on ``bus`` carry as their deadline, from the wire."""
    raw = bus.transport()

    def heard(channel, data):
        kind, value = codec.decode(data, channel)
        hop = (channel.split(".")[0], value[0].deadline) if kind == "request" else None
        if hop is not None and hop not in seen:         # a resend carries the same
            seen.append(hop)
    raw.subscribe(pattern, heard)
    return raw


@pytest.fixture
def site():
    made = []
    yield made
    for thing in reversed(made):
        thing.stop() if hasattr(thing, "stop") else thing.close()


def test_one_calls_deadline_through_every_hop(site):
    clock = ManualClock(T0, real_waits=True)
    local, team = MemoryBus(), MemoryBus()
    seen = []
    site += [_tap(local, r"TANK_REQ\..*", seen), _tap(team, r"MRTM_REQ\..*", seen)]

    tank_cfg = _config("tank", "receptionist", deadlines={"TourGuide.registerVisitor": 4.0})
    tank = Mrtm(tank_cfg, team.transport(), {}, clock=clock).start()
    tank_app_side = RpcEndpoint(local.transport(), "tank", prefix="TANK_", clock=clock)
    tank_app_side.serve(tank.serve_app)
    site += [tank, tank_app_side]

    behaviours = CobotBehaviours("cobot1", BUILDING, WallClock(), "Elevator-1")
    tour = behaviours.start_tour("Elevator-7", T0 + 60, T0 + 3600)["taskId"]

    def tour_guide(args, deadline):          # the tour guide node's service
        seen.append(("tour guide", deadline))
        return {"meetPlace": "Office-7412"}

    def behaviour_node(m, args, deadline):   # the ROS hop: what its request carries
        request = request_from_args(m, args, deadline)
        seen.append(("ROS request", deadline_of(request)))
        return behaviours.register_visitor(args, deadline_of(request), tour_guide)
    cobot = Mrtm(_config("cobot1", "companion", ["TourGuide"]), team.transport(),
                 {"TourGuide": behaviour_node}, clock=clock).start()
    site.append(cobot)
    assert tank.wait_for("TourGuide", 5)

    app = LocalClient(RpcEndpoint(local.transport(), "desk", prefix="TANK_", clock=clock),
                      "tank", deadlines=tank_cfg.deadline)
    args = {"taskId": tour, "visitor": "v-0000beef", "name": "", "age": "", "origin": "",
            "interests": "robots", "picture": "", "language": "", "consent": False}
    assert app.call("TourGuide", "registerVisitor", args) == {"meetPlace": "Elevator-7",
                                                              "heardBefore": 0}

    d0, m = T0 + 4.0, HOP_MARGIN_S      # Tank's config gives the method 4 s
    # (each tap hears on its own thread: the hops are compared by name, not by the order
    # the taps happened to append them)
    assert sorted(hop for hop, _ in seen) == ["MRTM_REQ", "ROS request", "TANK_REQ",
                                              "tour guide"]          # each hop once
    assert {hop: round(d, 6) for hop, d in seen} == {
        "TANK_REQ": d0,                      # the app's request, as it set it
        "MRTM_REQ": round(d0 - m, 6),        # Tank's MRTM to cobot1's, one hop less
        "ROS request": round(d0 - 2 * m, 6),     # cobot1's MRTM to its behaviour node
        "tour guide": round(d0 - 3 * m, 6)}      # the behaviours to the tour guide
    assert clock.now() == T0                 # one clock, read by every hop, unmoved


def test_a_tank_apps_call_ends_at_its_configs_deadline_for_the_method(site):
    local, team = MemoryBus(), MemoryBus()
    tank_cfg = _config("tank", "receptionist", deadlines={"Directory.people2office": 0.4})
    tank = Mrtm(tank_cfg, team.transport(), {}).start()
    tank_app_side = RpcEndpoint(local.transport(), "tank", prefix="TANK_")
    tank_app_side.serve(tank.serve_app)
    directory = Mrtm(_config("directory", "agent", ["Directory"]), team.transport(),
                     {"Directory": lambda m, a, d: time.sleep(3.0) or {"office": "late"}})
    site += [tank, tank_app_side, directory.start()]
    assert tank.wait_for("Directory", 5)
    app = LocalClient(RpcEndpoint(local.transport(), "desk", prefix="TANK_"), "tank",
                      deadlines=tank_cfg.deadline)
    t0 = time.monotonic()
    with pytest.raises(Timeout):
        app.call("Directory", "people2office", {"personName": "Manuela Veloso"})
    took = time.monotonic() - t0
    # the config's 0.4 s, where the catalogue's 2 s (and a second more) applied before
    assert 0.3 < took < 1.0, took


def test_a_call_without_a_deadline_counts_the_methods_own():
    clock = ManualClock(T0)
    captured = []

    class Endpoint:
        me, clock = "desk", ManualClock(T0)

        def call(self, req, ack_timeout):
            captured.append(req.deadline)
            return Reply.success(req, "tank", {"office": "Office-7002"})
    app = LocalClient(Endpoint(), "tank", clock=clock)
    app.call("Directory", "people2office", {"personName": "Manuela Veloso"})
    app.call("Directory", "people2office", {"personName": "Manuela Veloso"}, deadline=T0 + 9)
    assert captured == [T0 + 2.0, T0 + 9]
