"""The CoBot MRTM node: every catalogue method as a ROS service of the robot.

A call whose provider is this CoBot goes to its own behaviour node; any other goes over
the team bus (LCM) to the robot the locator picks.

ROS interface (names relative to the robot's namespace):
  services  mrtm/<Interface>/<method> for every catalogue method (mrtm/<Interface><Method>)
  topics    behaviours/state (mrtm/RobotState, in): availability for the announces
            behaviours/pose  (mrtm/RobotPose, in): position for the announces
            mrtm/diagnostics (mrtm/BusDiagnostics, out, 1 Hz): team-bus counters and drops
  params    ~config  the bridge config YAML (or the first command-line argument)
"""
from __future__ import annotations

import logging
import sys
from concurrent.futures import ThreadPoolExecutor

import rospy

from mrtm import catalogue
from mrtm.bridge.builtins import make_builtin
from mrtm.bridge.config import ConfigError, load_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.core.errors import MrtmError
from mrtm.core.registry import Position
from mrtm.teambus.diagnostics import bus_fields
from mrtm.teambus.codec import check_lcm
from mrtm.teambus.transports import open_config_bus
from mrtm.ros.providers import RosServiceProvider
from mrtm.ros.services import check_srv, offer, service_name


def _libc():
    try:
        import ctypes
        return ctypes.CDLL("libc.so.6")
    except OSError:
        return None


def build_providers(config, pool):
    providers = {}
    for iface, pc in config.providers.items():
        if pc.via == "ros":
            providers[iface] = RosServiceProvider(pc.address, pool)
        elif pc.via == "builtin":
            providers[iface] = make_builtin(pc, config.source)
        else:
            raise ConfigError(f"{config.source}: key 'providers.{iface}': a CoBot reaches "
                              "its providers over ROS or builtin, not LCM")
    return providers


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
        pool = ThreadPoolExecutor(max_workers=16, thread_name_prefix="provider")
        providers = build_providers(config, pool)
        transport = open_config_bus(config)
    except MrtmError as exc:
        rospy.logfatal("cobot_mrtm: %s", exc)
        sys.exit(2)
    mrtm = Mrtm(config, transport, providers).start()
    from mrtm.msg import RobotPose, RobotState

    rospy.Subscriber("behaviours/state", RobotState,
                     lambda msg: mrtm.set_state(available=msg.available), queue_size=10)
    rospy.Subscriber("behaviours/pose", RobotPose,
                     lambda msg: mrtm.set_state(position=Position(msg.place, msg.floor,
                                                                  msg.x, msg.y)),
                     queue_size=1)

    def serve(m):
        return lambda args: mrtm.call(m.interface, m.name, args)

    services = [offer(m, service_name("mrtm", m), serve(m)) for m in catalogue.methods()]
    rospy.on_shutdown(lambda: (mrtm.stop(), transport.close()))
    from mrtm.msg import BusDiagnostics
    diag = rospy.Publisher("mrtm/diagnostics", BusDiagnostics, queue_size=1)

    libc = _libc()

    def publish_diagnostics(event):
        if libc is not None:
            libc.malloc_trim(0)     # hand the heap freed after a burst of calls back to the OS
        diag.publish(BusDiagnostics(stamp=rospy.Time.now(), robot=config.robot,
                                    **bus_fields(transport)))

    rospy.Timer(rospy.Duration(1.0), publish_diagnostics)
    rospy.loginfo("cobot_mrtm %s: %d services, providers %s, team bus %s", config.robot,
                  len(services), ", ".join(sorted(providers)) or "none", config.team_bus)
    rospy.spin()
