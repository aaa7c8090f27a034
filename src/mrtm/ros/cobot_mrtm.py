"""The CoBot MRTM node: every catalogue method as a ROS service of the robot.

A call whose provider is this CoBot goes to its own behaviour node; any other goes over
the team bus (LCM) to the robot the locator picks.

ROS interface (names relative to the robot's namespace):
  services  mrtm/<Interface>/<method> for every catalogue method (mrtm/<Interface><Method>)
  topics    behaviours/state (mrtm/RobotState, in): availability for the announces
            behaviours/pose  (mrtm/RobotPose, in): position for the announces
            mrtm/diagnostics (mrtm/BusDiagnostics, out, 1 Hz): team-bus counters and drops
            /diagnostics (diagnostic_msgs/DiagnosticArray, out, 1 Hz): the team bus, the
            registry and pending calls, OK / WARN / ERROR (mrtm.ros.diagnostics)
  params    ~config       the bridge config YAML (or the first command-line argument)
            ~diagnostics  thresholds, e.g. {drops_warn: 1, drops_error: 100, window_s: 10,
                          min_robots: 0, lease_warn_ratio: 0.25, pending_warn: 50,
                          pending_error: 500} (these are the defaults)
"""
from __future__ import annotations

import logging
import sys

import rospy

from mrtm import catalogue
from mrtm.bridge.builtins import build_providers
from mrtm.bridge.config import load_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.core.errors import MrtmError
from mrtm.core.registry import Position
from mrtm.teambus.diagnostics import bus_fields
from mrtm.wire.codec import check_lcm
from mrtm.wire.opener import open_config_bus
from mrtm.ros.diagnostics import DropWindow, Thresholds, assess, to_message
from mrtm.ros.providers import RosServiceProvider, Watchdog
from mrtm.ros.services import check_srv, offer, service_name


def _libc():
    try:
        import ctypes
        return ctypes.CDLL("libc.so.6")
    except OSError:
        return None


def main(argv=None) -> None:
    argv = rospy.myargv(sys.argv if argv is None else argv)
    rospy.init_node("mrtm")
    logging.getLogger("mrtm").setLevel(logging.INFO)
    path = rospy.get_param("~config", argv[1] if len(argv) > 1 else "")
    if not path:
        rospy.logfatal("cobot_mrtm: give the bridge config: _config:=FILE.yaml or FILE.yaml")
        sys.exit(2)
    try:
        config = load_config(path)
        for m in catalogue.methods():
            check_srv(m)
            check_lcm(m)
        watchdog = Watchdog()
        providers = build_providers(config, "ros", lambda pc: RosServiceProvider(
            pc.address, watchdog), "a CoBot")
        bus = open_config_bus(config)
        thresholds = Thresholds.from_param(rospy.get_param("~diagnostics", None),
                                           rospy.resolve_name("~diagnostics"))
    except MrtmError as exc:
        rospy.logfatal("cobot_mrtm: %s", exc)
        sys.exit(2)
    mrtm = Mrtm(config, bus.transport, providers, sealer=bus.sealer).start()
    from mrtm.msg import RobotPose, RobotState

    rospy.Subscriber("behaviours/state", RobotState,
                     lambda msg: mrtm.set_state(available=msg.available), queue_size=10)
    rospy.Subscriber("behaviours/pose", RobotPose,
                     lambda msg: mrtm.set_state(position=Position(msg.place, msg.floor,
                                                                  msg.x, msg.y)),
                     queue_size=1)

    def serve(m):     # a ROS caller's deadline, if it gave one; else the config's
        return lambda args, deadline: mrtm.call(m.interface, m.name, args, deadline=deadline)

    services = [offer(m, service_name("mrtm", m), serve(m)) for m in catalogue.methods()]
    rospy.on_shutdown(lambda: (mrtm.stop(), bus.close()))
    from mrtm.msg import BusDiagnostics
    from diagnostic_msgs.msg import DiagnosticArray
    diag = rospy.Publisher("mrtm/diagnostics", BusDiagnostics, queue_size=1)
    standard = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
    drops = DropWindow(thresholds.window_s)

    libc = _libc()

    def publish_diagnostics(event):
        if libc is not None:
            libc.malloc_trim(0)     # hand the heap freed after a burst of calls back to the OS
        stamp, fields = rospy.Time.now(), bus_fields(bus.transport)
        diag.publish(BusDiagnostics(stamp=stamp, robot=config.robot, **fields))
        now = mrtm.clock.now()
        registry = [(e.robot_id, e.lease_left(now), e.announce.lease_s)
                    for e in mrtm.registry.entries(now)]
        standard.publish(to_message(config.robot, assess(
            config.robot, fields, drops.add(sum(fields["drop_counts"])), registry,
            len(mrtm.rpc.pending), thresholds), stamp))

    rospy.Timer(rospy.Duration(1.0), publish_diagnostics)
    rospy.loginfo("cobot_mrtm %s: %d services, providers %s, team bus %s", config.robot,
                  len(services), ", ".join(sorted(providers)) or "none", config.team_bus)
    rospy.spin()
