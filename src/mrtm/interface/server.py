"""``mrtm-guide-interface``: serves the Robot Guide Interface and relays operator commands.

  mrtm-guide-interface --bus URL [--key FILE] [--port 8080] [--host 127.0.0.1] [--building FILE]

GET /            the page (live: it polls /api/state)
GET /api/state   robots, positions, groups with profiles, tours told, coverage
GET /api/floors  the building's floor plans
POST /api/command {"robot": ..., "command": "admit"|"remove"|"set_topics",
                   "participant": {"id": ..., "name": ..., "interests": [...]},
                   "topics": [...]}     sent to that guide over the team bus
"""
from __future__ import annotations

import argparse
import itertools
import json
import logging
import signal
import sys
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from mrtm.bridge import channels
from mrtm.lcmbus import codec, collab_codec
from mrtm.collab.status import COMMANDS, GuideCommand, Member
from mrtm.core.errors import MrtmError
from mrtm.lcmbus.team_bus import open_team_bus
from mrtm.interface.state import TeamView
from mrtm.paths import config_path
from mrtm.robot.building import Building

__all__ = ["GuideInterface", "main"]

log = logging.getLogger(__name__)
PAGE = Path(__file__).with_name("page.html")
_ids = itertools.count(1)


class CommandError(MrtmError, ValueError):
    """A command the interface cannot send; the message says why."""


def parse_command(body: dict) -> GuideCommand:
    if not isinstance(body, dict):
        raise CommandError("a JSON object is expected")
    robot, command = body.get("robot"), body.get("command")
    if not isinstance(robot, str) or not robot:
        raise CommandError("'robot' is required")
    if command not in COMMANDS:
        raise CommandError(f"'command' must be one of {', '.join(COMMANDS)}")
    member = None
    if command in ("admit", "remove"):
        p = body.get("participant") or {}
        pid = str(p.get("id", "")).strip()
        if not pid or not pid.replace("_", "").replace("-", "").isalnum():
            raise CommandError("'participant.id' is required: letters, digits, _ and -")
        interests = p.get("interests") or []
        if isinstance(interests, str):
            interests = [t.strip() for t in interests.split(",") if t.strip()]
        member = Member(pid, str(p.get("name", "")), str(p.get("age", "")),
                        str(p.get("origin", "")), str(p.get("city", "")), tuple(interests))
    topics = body.get("topics") or []
    if isinstance(topics, str):
        topics = [t.strip() for t in topics.split(",") if t.strip()]
    if command == "set_topics" and not topics:
        raise CommandError("'topics' must list at least one topic")
    return GuideCommand(robot, command, member, tuple(topics), f"ui-{next(_ids)}")


class GuideInterface:
    """Listens to the team bus and serves the page; ``send(cmd)`` reaches a guide."""

    def __init__(self, bus_url: str, building: Building | None = None,
                 key_file: str | None = None):
        self.view = TeamView(building)
        self.transport = open_team_bus(bus_url, "guide-interface", key_file)
        self.transport.subscribe(channels.ANNOUNCE, self._on_announce)
        self.transport.subscribe(collab_codec.STATUS_CHANNEL, self._on_status)
        self.transport.publish(channels.PROBE, codec.encode_probe("guide-interface", 0))

    def _on_announce(self, channel, data):
        try:
            kind, a = codec.decode(data)
        except codec.DecodeError:
            return
        if isinstance(a, codec.Leaving):
            self.view.on_leave(a)
        elif kind == "announce":
            self.view.on_announce(a)

    def _on_status(self, channel, data):
        try:
            self.view.on_status(collab_codec.decode_status(data))
        except codec.DecodeError:
            return

    def send(self, cmd: GuideCommand) -> None:
        self.transport.publish(collab_codec.command_channel(cmd.robot),
                               collab_codec.encode_command(cmd))
        self.view.commands.append({"id": cmd.id, "robot": cmd.robot, "command": cmd.command,
                                   "participant": cmd.participant.id if cmd.participant else "",
                                   "topics": list(cmd.topics)})
        log.info("sent %s to %s", cmd.command, cmd.robot)

    def handler(self):
        ui = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, fmt, *args):
                log.debug("http: " + fmt, *args)

            def _json(self, code, obj):
                data = json.dumps(obj).encode()
                self.send_response(code)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def do_GET(self):
                if self.path in ("/", "/index.html"):
                    data = PAGE.read_bytes()
                    self.send_response(200)
                    self.send_header("Content-Type", "text/html; charset=utf-8")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                elif self.path == "/api/state":
                    self._json(200, ui.view.snapshot())
                elif self.path == "/api/floors":
                    self._json(200, ui.view.floors())
                else:
                    self._json(404, {"error": f"no such page {self.path}"})

            def do_POST(self):
                if self.path != "/api/command":
                    return self._json(404, {"error": f"no such endpoint {self.path}"})
                try:
                    length = int(self.headers.get("Content-Length") or 0)
                    if length > 65536:
                        raise CommandError("request too large")
                    cmd = parse_command(json.loads(self.rfile.read(length) or b"{}"))
                except (CommandError, ValueError) as exc:
                    return self._json(400, {"error": str(exc)})
                ui.send(cmd)
                self._json(200, {"sent": cmd.id})

        return Handler

    def serve(self, host: str, port: int) -> ThreadingHTTPServer:
        server = ThreadingHTTPServer((host, port), self.handler())
        threading.Thread(target=server.serve_forever, daemon=True, name="http").start()
        return server


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-guide-interface",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--bus", required=True, help="team-bus URL")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8080)
    parser.add_argument("--building", default=str(config_path("building.yaml")))
    parser.add_argument("--key", help="team key file, when the team bus is signed")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    ui = GuideInterface(args.bus, Building.from_yaml(args.building), args.key)
    server = ui.serve(args.host, args.port)
    print(f"guide interface on http://{args.host}:{server.server_port}/", flush=True)
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    done.wait()
    server.shutdown()
    ui.transport.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
