"""Tank's receptionist application (paper §6.1): greets visitors, finds offices, books
escorts and tour guides through its MRTM, over Tank's local LCM bus.

``mrtm-receptionist CONFIG.yaml [--script VISITORS.yaml | --script -] [--log FILE]
[--booking bids|first_free]``:
without a script, a person plays the visitor at the keyboard. A script lists visitors and
their answers (keys: the questions of ``mrtm.desk.conversation.QUESTIONS``); a list gives
the answers to a question Tank asks again, in order (``interests``: a list of topics is
one answer, a list of such lists the answers in order); a visitor whose answers are used
up says nothing more, which gives the question up. ``picture``: an image file Tank's
camera stands in for (PNG, JPEG or SVG, relative to the script; else Tank draws an
avatar). ``--script -`` reads one visitor a line (a JSON or YAML flow mapping) from stdin,
each served as it arrives (a day's visitors at one desk)::

    visitors:
      - {name: Alice, wants: visit, person: Manuela Veloso, escort: yes}
      - {name: Cleo, wants: visit, person: [Nobody, manuela], escort: no}
      - {name: Bob, wants: tour, interests: [[robots], [history]], consent: yes, age: 40,
         origin: Chile, picture: bob.png}
      - {name: Cy, wants: tour, join: yes, interests: [history], consent: no}

What Tank says and hears is printed (``TANK:``, ``VISITOR:``, one ``OUTCOME:`` JSON line per
visitor); what went wrong inside the system goes to the log (``--log FILE``, else stderr).
"""
from __future__ import annotations

import argparse
import json
import logging
import sys

import yaml

from pathlib import Path

from mrtm.bridge.config import ConfigError, load_config
from mrtm.bridge.rpc import RpcEndpoint
from mrtm.core.clock import shared_sim_clock
from mrtm.core.errors import BadArguments, MrtmError
from mrtm.core.scheduler import task_robot
from mrtm.teambus import channels
from mrtm.wire.collab_codec import decode_bookings
from mrtm.desk.conversation import BOOKINGS, Receptionist
from mrtm.lcmbus.local import LocalClient
from mrtm.lcmbus.transport import LcmTransport
from mrtm.security.keys import load_key
from mrtm.security.returncodes import ReturnCodes
from mrtm.visitor_profile import picture_from_file

_logger = logging.getLogger("mrtm.desk")

__all__ = ["Receptionist", "ScriptedVisitor", "main"]


class ScriptedVisitor:
    """Answers from a script: one dict of answers per visitor (module docstring)."""

    def __init__(self, visitors: list[dict], source: str = "script", folder: Path = Path(".")):
        for i, v in enumerate(visitors):
            _check(v, f"{source}: visitors[{i}]")
        self.visitors = visitors
        self.folder = folder
        self.current: dict = {}
        self._asked: dict[str, int] = {}

    @classmethod
    def load(cls, path) -> "ScriptedVisitor":
        data = yaml.safe_load(open(path)) or {}
        visitors = data.get("visitors") if isinstance(data, dict) else None
        if not isinstance(visitors, list):
            raise ConfigError(f"{path}: key 'visitors' must be a list")
        return cls(visitors, str(path), Path(path).parent)

    def begin(self, visitor: dict) -> None:
        """``visitor`` is the one at the desk now."""
        self.current, self._asked = visitor, {}

    def photo(self) -> str:
        """The visitor's picture from their image file; "" without one (or a file that is
        no picture: logged)."""
        path = self.current.get("picture")
        if not path:
            return ""
        try:
            return picture_from_file(self.folder / str(path))
        except BadArguments as exc:
            _logger.warning("no picture of the visitor: %s", exc)
            return ""

    def answer(self, key: str, question: str) -> str:
        n = self._asked.get(key, 0)
        self._asked[key] = n + 1
        answers = _answers(key, self.current.get(key))
        return _text(answers[n]) if n < len(answers) else ""


class BookingsSeen:
    """Tank's MRTM's bookings table as it sends it on Tank's local bus
    (``<local_prefix>BOOKINGS``): ``current(task)`` is ``(robot, state, reason)`` of the
    booking that task id was given for."""

    def __init__(self, transport, prefix: str):
        self._rows: dict[str, dict] = {}
        transport.subscribe(channels.bookings(prefix), self._on_table)

    def _on_table(self, channel: str, data: bytes) -> None:
        try:
            _, _, rows = decode_bookings(data)
        except MrtmError:
            return
        self._rows = {t: r for r in rows for t in r["tasks"]}

    def current(self, task: str) -> tuple[str, str, str]:
        r = self._rows.get(task)
        return (task_robot(task), "under_way", "") if r is None else (
            r["robot"], r["state"], r["reason"])


def _check(visitor, where: str) -> dict:
    if not isinstance(visitor, dict) or "wants" not in visitor:
        raise ConfigError(f"{where}: needs at least 'wants'")
    return visitor


def _stream(lines):
    """The visitors of ``--script -``: one a line; a bad line is reported and skipped."""
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            yield _check(yaml.safe_load(line), f"stdin line {n}")
        except (yaml.YAMLError, ConfigError) as exc:
            print(f"mrtm-receptionist: {exc}".splitlines()[0], file=sys.stderr, flush=True)


def _answers(key: str, value) -> list:
    if value is None:
        return []
    if not isinstance(value, list):
        return [value]
    if key == "interests" and not any(isinstance(v, list) for v in value):
        return [value]
    return value


def _text(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (list, tuple)):
        return ", ".join(map(str, value))
    return str(value)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-receptionist", description=__doc__.splitlines()[0])
    parser.add_argument("config", help="Tank's bridge config YAML (robot id, local_bus)")
    parser.add_argument("--script", help="visitors and their answers (YAML; -: one a line "
                                         "on stdin); else the keyboard")
    parser.add_argument("--log", help="where what went wrong inside the system is written "
                                      "(default: stderr)")
    parser.add_argument("--booking", choices=BOOKINGS, default="bids",
                        help="how a new tour's guide is chosen: the best quote of the free "
                             "guides by the config's bids rule, or the first free (default: "
                             "bids)")
    parser.add_argument("--topics", help="what the guides speak about, comma-separated "
                                         "(default: the Guided Tour ontology's subjects)")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        if not config.local_bus:
            raise ConfigError(f"{args.config}: key 'local_bus': the receptionist needs it")
        script = ScriptedVisitor([]) if args.script == "-" else \
            ScriptedVisitor.load(args.script) if args.script else None
        handler = logging.FileHandler(args.log) if args.log else logging.StreamHandler()
    except (MrtmError, OSError, yaml.YAMLError) as exc:
        print(f"mrtm-receptionist: {exc}", file=sys.stderr)
        return 2
    handler.setFormatter(logging.Formatter("%(asctime)s mrtm-receptionist: %(message)s"))
    logging.getLogger("mrtm.desk").addHandler(handler)
    if args.topics:
        topics = [t.strip() for t in args.topics.split(",") if t.strip()]
    else:
        from mrtm.evaluation.generator import TOPICS as topics
    transport = LcmTransport(config.local_bus)
    client = LocalClient(RpcEndpoint(transport, "receptionist", prefix=config.local_prefix),
                         config.robot, config.ack_timeout_s, deadlines=config.deadline)
    booked = BookingsSeen(transport, config.local_prefix)
    # return codes stand for pseudonyms under the team key: without one, none is given
    codes = ReturnCodes(load_key(config.team_key_file)) if config.team_key_file else None

    typed = script is None and sys.stdin.isatty()    # answers typed are on the terminal

    def log(line):
        if not (typed and line.startswith("VISITOR: ")):
            print(line, flush=True)

    def served(tank):
        log(f"OUTCOME: {json.dumps(tank.serve(), sort_keys=True)}")

    now = shared_sim_clock().now     # real time, or a demo's simulated day
    if script is None:
        prompt = "> " if sys.stdout.isatty() else ""
        tank = Receptionist(client, lambda key, q: input(prompt), log, topics, now=now,
                            current=booked.current, booking=args.booking, codes=codes)
        try:
            while True:
                served(tank)
        except (EOFError, KeyboardInterrupt):
            pass
    else:
        tank = Receptionist(client, script.answer, log, topics, now=now, photo=script.photo,
                            current=booked.current, booking=args.booking, codes=codes)
        for visitor in _stream(sys.stdin) if args.script == "-" else script.visitors:
            script.begin(visitor)
            served(tank)
    transport.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
