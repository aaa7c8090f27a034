"""The MRTM of a robot without ROS (Tank) or of an agent: an LCM process.

``mrtm-lcm CONFIG.yaml`` joins the team bus; with ``local_bus`` in the config it also
serves the robot's apps on that bus (target = the robot id) and reaches its ``lcm``
providers there. Nothing in this process imports ROS.
"""
from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading

import mrtm_lcm
from mrtm import catalogue
from mrtm.bridge.builtins import build_providers
from mrtm.bridge.config import load_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.core.errors import MrtmError
from mrtm.wire.codec import check_lcm
from mrtm.lcmbus.local import LcmProvider
from mrtm.teambus import channels
from mrtm.wire.collab_codec import encode_bookings
from mrtm.teambus.diagnostics import bus_fields
from mrtm.wire.opener import open_config_bus
from mrtm.lcmbus.transport import LcmTransport

__all__ = ["LcmMrtm", "main"]

log = logging.getLogger(__name__)



class LcmMrtm:
    """The team-bus MRTM plus, when configured, the robot's local LCM bus."""

    def __init__(self, config):
        for m in catalogue.methods():
            check_lcm(m)
        self.config = config
        self.bus = open_config_bus(config)
        self.team = self.bus.transport
        self.local = LcmTransport(config.local_bus) if config.local_bus else None
        self.local_rpc = RpcEndpoint(self.local, config.robot, prefix=config.local_prefix) \
            if self.local else None
        providers = build_providers(
            config, "lcm", lambda pc: LcmProvider(self.local_rpc, pc.address,
                                                  config.ack_timeout_s), "an LCM robot")
        self.mrtm = Mrtm(config, self.team, providers, sealer=self.bus.sealer)
        if self.local is not None:         # the desk hears where its bookings went
            self.mrtm.keeper.on_change = lambda booking: self.local.publish(
                channels.bookings(config.local_prefix), encode_bookings(
                    config.robot, int(self.mrtm.clock.now() * 1e6),
                    self.mrtm.keeper.bookings.rows()))

    def start(self) -> "LcmMrtm":
        self.mrtm.start()
        if self.local_rpc is not None:
            self.local_rpc.serve(self.mrtm.serve_app)
        return self

    def publish_diagnostics(self) -> None:
        """The team-bus counters on the local bus (``<local_prefix>DIAGNOSTICS``), with the
        local bus's own drops as ``local.<reason>``."""
        if self.local is None:
            return
        msg = mrtm_lcm.diagnostics_t()
        msg.robot, msg.utime = self.config.robot, int(self.mrtm.clock.now() * 1e6)
        for name, value in bus_fields(self.team, self.local).items():
            setattr(msg, name, value)
        msg.n_drops = len(msg.drop_reasons)
        self.local.publish(channels.diagnostics(self.config.local_prefix), msg.encode())

    def sweep(self) -> None:
        """Forget the app's old replies when no request comes (the team side's are swept
        by the MRTM's announcer)."""
        if self.local_rpc is not None:
            self.local_rpc.sweep()

    def stop(self) -> None:
        self.mrtm.stop()
        if self.local_rpc is not None:
            self.local_rpc.close()
        for t in (self.team, self.local):
            if t is not None:
                t.close()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-lcm", description=__doc__.splitlines()[0])
    parser.add_argument("config", help="bridge config YAML")
    parser.add_argument("-v", "--verbose", action="store_true")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(asctime)s %(name)s %(levelname)s: %(message)s")
    try:
        bridge = LcmMrtm(load_config(args.config)).start()
    except MrtmError as exc:
        print(f"mrtm-lcm: {exc}", file=sys.stderr)
        return 2
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    c = bridge.config
    print(f"mrtm-lcm {c.robot} ({c.kind}) up: providers {', '.join(sorted(c.providers)) or 'none'}"
          f"; team bus {c.team_bus}" + (f"; local bus {c.local_bus}" if c.local_bus else ""),
          flush=True)
    while not done.wait(1.0):
        bridge.publish_diagnostics()
        bridge.sweep()
    dropped = bridge.team.counters.snapshot()["dropped"]
    if dropped:
        print(f"mrtm-lcm {c.robot}: dropped team-bus messages: {dropped}", flush=True)
    bridge.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
