"""``mrtm-guide-interface``: serves the Robot Guide Interface to operators and relays their
commands to the guides over the team bus: a change to a guide on its command channel, a
visitor to add to its tour through the interface's own MRTM (TourGuide.registerVisitor, as
Tank's desk does), a content change signed as the interface's operator (under a roster:
``mrtm.tools.content``). It keeps the guides' records (the tours given, visitors' pictures) and
asks the guides for what it lacks, once a second.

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

from mrtm.bridge.config import parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.collab.status import GuideCommand
from mrtm.core.errors import MrtmError, NoProvider, NotFound, UnknownTask
from mrtm.interface.auth import OperatorSecret
from mrtm.interface.commands import NewVisitor
from mrtm.interface.options import ServeOptions
from mrtm.interface.state import TeamView
from mrtm.interface.tours import ToursView
from mrtm.interface.web import InterfaceServer, make_handler
from mrtm.kb.changes import ChangeError
from mrtm.robot.distances import BuildingDistances
from mrtm.security.identity import load_identity
from mrtm.tools.content import ContentPublisher
from mrtm.paths import config_path
from mrtm.robot.building import Building
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec
from mrtm.wire.listeners import TeamListener
from mrtm.security.privacy import pseudonym
from mrtm.wire.opener import open_team_bus
from mrtm.visitor_profile import profile_args

__all__ = ["GuideInterface", "main"]

log = logging.getLogger(__name__)


class GuideInterface:
    """Listens to the team bus and serves the page; ``send(cmd)`` reaches a guide. An
    interface that cannot sign (a roster, and no identity) sees but adds no visitor."""

    def __init__(self, bus_url: str, building: Building | None = None,
                 key_file: str | None = None, identity_file: str | None = None,
                 roster_file: str | None = None):
        self.bus = open_team_bus(bus_url, "guide-interface", key_file,
                                 identity_file=identity_file, roster_file=roster_file)
        self.transport, self.me, self.sealer = self.bus.transport, self.bus.sender, self.bus.sealer
        self.team = TeamListener(self.transport, me=self.me, status=True, sealer=self.sealer)
        self.tours = ToursView(self.me)
        self.transport.subscribe(channels.exactly(channels.RECORD), self._on_record)
        self.view = TeamView(self.team, building, tours=self.tours)
        self.transport.subscribe(channels.exactly(channels.BOOKINGS), self._on_bookings)
        self.mrtm = None
        if identity_file or not roster_file:
            self.mrtm = Mrtm(parse_config({"robot": self.me, "kind": "agent",
                                           "team_bus": bus_url}, "mrtm-guide-interface"),
                             self.transport, {}, sealer=self.sealer).start()
        self.publisher, self.no_publisher = None, (
            "this interface publishes content only under a team roster, as an operator "
            "(--roster, --identity)")
        if identity_file and roster_file:
            try:
                self.publisher = ContentPublisher(
                    self.transport, load_identity(identity_file), self.bus.roster,
                    BuildingDistances(building) if building is not None else None)
            except ChangeError as exc:
                self.no_publisher = str(exc)
        self.team.probe()
        self._stop = threading.Event()
        threading.Thread(target=self._ask, daemon=True, name="records").start()

    def _on_bookings(self, channel: str, data: bytes) -> None:
        try:
            holder, _, rows = collab_codec.decode_bookings(data)
        except MrtmError:
            self.transport.counters.drop("malformed")
            return
        self.view.bookings[holder] = rows

    def send(self, cmd: GuideCommand | NewVisitor) -> dict:
        """A change to a guide, or a visitor for its tour; what the guide answered
        (MrtmError when it could not take the visitor)."""
        if isinstance(cmd, NewVisitor):
            return self.register(cmd)
        self.transport.publish(channels.command(cmd.robot), collab_codec.encode_command(
            cmd, self.sealer))
        self._sent(cmd.id, cmd.robot, cmd.command,
                   cmd.participant.id if cmd.participant else "", cmd.topics)
        return {}

    def register(self, v: NewVisitor) -> dict:
        """The visitor joins the tour guide ``v.robot`` holds, by TourGuide.registerVisitor."""
        if self.mrtm is None:
            raise NoProvider("this interface has no identity to sign with (--identity): it "
                             "cannot hand visitors to a guide")
        status = self.team.statuses(self.view.stale_s).get(v.robot)
        if status is None:
            raise NotFound(f"no guide {v.robot} is on the team")
        if not status.tour:
            raise UnknownTask(f"{v.robot} holds no tour: a visitor joins a booked tour "
                              "(TourGuide.startTour, as Tank's desk books one)")
        pid = pseudonym()
        got = self.mrtm.call("TourGuide", "registerVisitor", {
            "taskId": status.tour, **profile_args(pid, v.interests, v.consent, v.name, v.age,
                                                  v.origin)})
        self._sent(v.id, v.robot, "admit", pid, ())
        return {"visitor": pid, "meetPlace": got["meetPlace"]}

    def _sent(self, cid, robot, command, participant, topics) -> None:
        self.view.commands.append({"id": cid, "robot": robot, "command": command,
                                   "participant": participant, "topics": list(topics)})
        log.info("sent %s to %s", command, robot)

    def _on_record(self, channel: str, data: bytes) -> None:
        try:
            record = collab_codec.decode_record(data, self.sealer)
        except codec.DecodeError as exc:
            self.transport.counters.drop(exc.reason)
            return
        named = {m.picture: s.robot for s in self.team.statuses().values() for m in s.group
                 if m.picture}
        self.tours.on_record(record, named)

    def _ask(self) -> None:
        """Once a second: ask the guides for the records and pictures the page lacks."""
        while not self._stop.wait(1.0):
            try:
                for want in self.tours.wants(self.team.statuses(self.view.stale_s)):
                    self.transport.publish(channels.RECORD, collab_codec.encode_record(want))
            except Exception:  # a bus that went away at shutdown: the page stays up
                log.debug("asking the guides", exc_info=True)

    def close(self) -> None:
        self._stop.set()
        if self.mrtm is not None:
            self.mrtm.stop()
        self.transport.close()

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
        ui.close()
        return 1
    log.info("answering to %s", ", ".join(sorted(options.site().names)))
    print(f"guide interface on {options.url(server.server_port)}", flush=True)
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    done.wait()
    server.shutdown()
    ui.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
