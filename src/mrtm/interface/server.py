"""``mrtm-guide-interface``: serves the Robot Guide Interface to operators and relays their
commands to the guides over the team bus.

  mrtm-guide-interface --bus URL [--key FILE] --operator-secret FILE [--host 127.0.0.1]
      [--port 8080] [--server-name NAME ...] [--tls-cert FILE [--tls-key FILE]]
      [--trusted-network] [--trusted-origin URL ...] [--building FILE]

The routes and the checks every request passes: ``mrtm.interface.web``.
"""
from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading

from mrtm.collab.status import GuideCommand
from mrtm.core.errors import MrtmError
from mrtm.interface.auth import OperatorSecret
from mrtm.interface.options import ServeOptions
from mrtm.interface.state import TeamView
from mrtm.interface.web import InterfaceServer, make_handler
from mrtm.paths import config_path
from mrtm.robot.building import Building
from mrtm.teambus import channels, collab_codec
from mrtm.teambus.listeners import TeamListener
from mrtm.teambus.transports import open_team_bus, sealer_of

__all__ = ["GuideInterface", "main"]

log = logging.getLogger(__name__)


class GuideInterface:
    """Listens to the team bus and serves the page; ``send(cmd)`` reaches a guide."""

    def __init__(self, bus_url: str, building: Building | None = None,
                 key_file: str | None = None, identity_file: str | None = None,
                 roster_file: str | None = None):
        self.transport = open_team_bus(bus_url, "guide-interface", key_file,
                                       identity_file=identity_file, roster_file=roster_file)
        self.team = TeamListener(self.transport, me="guide-interface", status=True)
        self.team.probe()
        self.view = TeamView(self.team, building)

    def send(self, cmd: GuideCommand) -> None:
        self.transport.publish(channels.command(cmd.robot), collab_codec.encode_command(
            cmd, sealer_of(self.transport)))
        self.view.commands.append({"id": cmd.id, "robot": cmd.robot, "command": cmd.command,
                                   "participant": cmd.participant.id if cmd.participant else "",
                                   "topics": list(cmd.topics)})
        log.info("sent %s to %s", cmd.command, cmd.robot)

    def serve(self, options: ServeOptions, secret: OperatorSecret, tls=None) -> InterfaceServer:
        """Serve the page in a thread of its own; ``tls``: ``options.tls_context()``."""
        server = InterfaceServer(options, make_handler(self, options, secret), tls)
        threading.Thread(target=server.serve_forever, daemon=True, name="http").start()
        return server


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mrtm-guide-interface",
                                     description="Serve the Robot Guide Interface to operators and "
                                     "relay their commands to the guides.")
    parser.add_argument("--bus", required=True, help="team-bus URL")
    parser.add_argument("--key", help="team key file, when the team bus is signed")
    parser.add_argument("--identity", metavar="FILE",
                        help="the interface's identity (an operator's), under a team roster")
    parser.add_argument("--roster", metavar="FILE",
                        help="the team roster, when each robot signs as itself")
    parser.add_argument("--operator-secret", required=True, metavar="FILE",
                        help="the operators' secret (make one with: mrtm-keygen FILE)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on")
    parser.add_argument("--port", type=int, default=8080)
    parser.add_argument("--server-name", action="append", default=[], metavar="NAME",
                        help="a host name (or address) the operators' browsers use; repeatable")
    parser.add_argument("--tls-cert", metavar="FILE", help="serve HTTPS with this certificate")
    parser.add_argument("--tls-key", metavar="FILE",
                        help="the certificate's private key, unless --tls-cert holds it")
    parser.add_argument("--trusted-network", action="store_true",
                        help="serve plain HTTP beyond loopback: the network is trusted")
    parser.add_argument("--trusted-origin", action="append", default=[], metavar="URL",
                        help="another origin allowed to post (scheme://host[:port]); repeatable")
    parser.add_argument("--building", default=str(config_path("building.yaml")))
    return parser


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    try:
        options = ServeOptions(args.operator_secret, args.host, args.port,
                               tuple(args.server_name), args.tls_cert, args.tls_key,
                               args.trusted_network, tuple(args.trusted_origin))
        secret = OperatorSecret.from_file(options.secret_file)
        tls = options.tls_context()
        ui = GuideInterface(args.bus, Building.from_yaml(args.building), args.key,
                            args.identity, args.roster)
    except MrtmError as exc:
        print(f"mrtm-guide-interface: {exc}", file=sys.stderr)
        return 2
    try:
        server = ui.serve(options, secret, tls)
    except OSError as exc:
        print(f"mrtm-guide-interface: cannot listen on {options.host}:{options.port}: "
              f"{exc.strerror}", file=sys.stderr)
        ui.transport.close()
        return 1
    log.info("answering to %s", ", ".join(sorted(options.site().names)))
    print(f"guide interface on {options.url(server.server_port)}", flush=True)
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    done.wait()
    server.shutdown()
    ui.transport.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
