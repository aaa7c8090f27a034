"""``mrtm-team``: the live team, calls from the shell, and the team bus in LCM's tools,
whatever carries it (LCM or Zenoh).

  mrtm-team [--bus URL | --config FILE] [--wait S]     robots, kind, what each provides,
                                                       available or allocated, lease, position,
                                                       the languages it speaks;
                                                       Zenoh peers listed but not reached
  mrtm-team call Interface.method [ARG ...]            call a behaviour wherever it runs;
                                                       ARG is name=value or positional, times
                                                       are ISO 8601, 'now' or 'now+30m'
  mrtm-team record FILE [--seconds S]                  write the team bus to an LCM event log
  mrtm-team mirror LCM_URL [--seconds S]               republish it on an LCM bus (lcm-spy)
  mrtm-team relay URL [--seconds S]                    one team across two transports: carry
                                                       every message both ways, unchanged
  mrtm-team forget VISITOR                             every guide erases that visitor's data
                                                       now, and says so (VISITOR: an id, or
                                                       a return code, with the team key)
  mrtm-team holders                                    which guide holds whom
  mrtm-team bookings                                   the bookings each MRTM keeps for its
                                                       callers, with the robot each has now
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import sys
import threading
import time
from dataclasses import dataclass

from mrtm.bridge.config import load_config, parse_config
from mrtm.bridge.mrtm import Mrtm
from mrtm.core.errors import BadArguments, MrtmError, clip, name_of
from mrtm.core.locator import resolve_method
from mrtm.collab.status import PrivacyRequest
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec
from mrtm.security import returncodes
from mrtm.security.identity import load_identity
from mrtm.security.keys import load_key
from mrtm.wire.listeners import TeamListener
from mrtm.wire.opener import open_team_bus
from mrtm.timewin import from_iso

DEFAULT_BUS = "udpm://239.255.76.67:7667?ttl=1"
_REL = re.compile(r"now(?:\+(\d+(?:\.\d+)?)([smh]))?$")


def parse_value(m, field, text: str):
    """A command-line value of ``field``; BadArguments names it."""
    if field.type == "int32":
        try:
            return int(text)
        except ValueError:
            raise BadArguments(f"{m.qualname}: {field.name} must be an integer, "
                               f"not {clip(text)!r}") from None
    if field.type == "bool":
        if text.lower() not in ("true", "false", "yes", "no", "1", "0"):
            raise BadArguments(f"{m.qualname}: {field.name} must be true or false, "
                               f"not {clip(text)!r}")
        return text.lower() in ("true", "yes", "1")
    if field.type == "time":
        rel = _REL.match(text)
        if rel:
            n = float(rel.group(1) or 0)
            return time.time() + n * {"s": 1, "m": 60, "h": 3600, None: 1}[rel.group(2)]
        try:
            return from_iso(text)
        except ValueError as exc:
            raise BadArguments(f"{m.qualname}: {field.name}: {exc}") from None
    return text


def parse_call_args(m, words: list[str]) -> dict:
    names = [f.name for f in m.args]
    fields = {f.name: f for f in m.args}
    out, positional = {}, []
    for w in words:
        name, eq, value = w.partition("=")
        if eq and name in fields:
            out[name] = parse_value(m, fields[name], value)
        else:
            positional.append(w)
    free = [n for n in names if n not in out]
    if len(positional) > len(free):
        raise BadArguments(f"{m.qualname} takes {len(names)} argument(s): {', '.join(names)}")
    for name, value in zip(free, positional):
        out[name] = parse_value(m, fields[name], value)
    missing = [n for n in names if n not in out]
    if missing:
        raise BadArguments(f"{m.qualname}: missing {', '.join(missing)} "
                         f"(usage: {m.qualname} {' '.join(names)})")
    return out


@dataclass(frozen=True)
class Bus:
    """The team bus mrtm-team joins: URL, key, identity and roster (from --config, or
    --bus, --key, --identity, --roster; an --identity given wins over the config's)."""
    url: str
    key: str | None = None
    identity: str | None = None
    roster: str | None = None
    robot: str | None = None       # the config's robot, if any

    def open(self, me: str):
        """The team bus as ``me`` (a ``TeamBus``)."""
        return open_team_bus(self.url, me, self.key, identity_file=self.identity,
                             roster_file=self.roster)


def bus_from_args(args) -> Bus:
    if args.config:
        cfg = load_config(args.config)
        return Bus(cfg.team_bus, cfg.team_key_file, args.identity or cfg.identity_file,
                   args.roster or cfg.roster_file, cfg.robot)
    return Bus(args.bus or os.environ.get("MRTM_TEAM_BUS", DEFAULT_BUS), args.key,
               args.identity, args.roster)


def list_team(bus: Bus, wait: float, out=sys.stdout) -> int:
    me = f"mrtm-team-{os.getpid()}"
    opened = bus.open(me)
    team = TeamListener(opened.transport, me=me, sealer=opened.sealer)
    team.probe()
    time.sleep(wait / 2)      # a probe again, for peers a link to came up meanwhile
    team.probe()
    time.sleep(wait / 2)
    missing = opened.unreached()
    team.close()
    rows = team.registry.entries(time.time())
    print(f"{'ROBOT':<12} {'KIND':<13} {'STATE':<10} {'LEASE':>6}  {'POSITION':<24} "
          f"{'SPEAKS':<9} PROVIDES", file=out)
    for e in rows:
        a = e.announce
        pos = f"{a.position.place or '-'} (floor {a.position.floor})" if a.position.place else "-"
        state = "available" if a.available else "allocated"
        line = (f"{a.robot_id:<12} {a.kind:<13} {state:<10} {e.lease_left(time.time()):5.1f}s"
                f"  {pos:<24} {','.join(a.languages) or '-':<9} "
                f"{', '.join(sorted(a.provides)) or '-'}")
        if e.mismatches:
            line += f"   DRIFT, not called: {', '.join(e.mismatches)}"
        print(line, file=out)
    if not rows:
        print(f"(no robot answered on {bus.url} within {wait:g} s)", file=out)
    for endpoint in missing:
        print(f"NOT REACHED  {endpoint} (listed in connect=, no link: down, or a firewall)",
              file=out)
    return 0


def call(bus: Bus, qualname: str, words: list[str], wait: float,
         deadline: float | None) -> int:
    iface, _, meth = qualname.partition(".")
    try:
        m = resolve_method(iface, meth)
        call_args = parse_call_args(m, words)
    except MrtmError as exc:
        print(f"mrtm-team: {exc}", file=sys.stderr)
        return 2
    me = f"cli-{os.getpid()}"
    if bus.roster:          # under a roster, a caller signs as itself: an identity of its own
        if not bus.identity:
            print("mrtm-team: call under a team roster needs an identity: --identity FILE",
                  file=sys.stderr)
            return 2
        try:
            me = load_identity(bus.identity).name
        except MrtmError as exc:
            print(f"mrtm-team: {exc}", file=sys.stderr)
            return 2
        if me == bus.robot:
            print(f"mrtm-team: {me}'s own identity would make a second {me} on the team: "
                  "call with an identity of its own (an operator's): --identity FILE",
                  file=sys.stderr)
            return 2
    config = parse_config({"robot": me, "kind": "agent", "team_bus": bus.url, "lease_s": 4.0,
                           "announce_period_s": 2.0}, "mrtm-team")
    opened = bus.open(me)
    mrtm = Mrtm(config, opened.transport, {}, sealer=opened.sealer).start()
    try:
        mrtm.wait_for(iface, wait)
        result = mrtm.call(iface, meth, call_args, deadline=None if deadline is None
                           else mrtm.clock.now() + deadline)
    except MrtmError as exc:
        print(f"mrtm-team: {qualname} failed: {name_of(exc.code)} ({exc.code}): {exc}",
              file=sys.stderr)
        return 1
    finally:
        mrtm.stop()
        opened.close()
    for f in m.returns:
        print(f"{f.name}: {result.get(f.name)}")
    if not m.returns:
        print("ok")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-team", description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog=__doc__)
    parser.add_argument("--bus", help=f"team-bus URL (default $MRTM_TEAM_BUS or {DEFAULT_BUS})")
    parser.add_argument("--config", help="take the team-bus URL and key from this bridge config")
    parser.add_argument("--key", help="team key file, when the team bus is signed")
    parser.add_argument("--identity", help="this tool's identity file, under a team roster")
    parser.add_argument("--roster", help="the team roster, when each robot signs as itself")
    parser.add_argument("--wait", type=float, default=1.0, help="seconds to listen (1)")
    parser.add_argument("--deadline", type=float, help="seconds a call may take")
    parser.add_argument("--seconds", type=float, help="record, mirror, relay: stop after S s")
    parser.add_argument("command", nargs="?", choices=["list", "call", "record", "mirror",
                                                       "relay", "forget", "holders",
                                                       "bookings"],
                        default="list")
    parser.add_argument("method", nargs="?",
                        help="call: Interface.method; record: FILE; mirror, relay: URL")
    parser.add_argument("args", nargs="*", help="arguments, for call")
    args = parser.parse_args(argv)
    try:
        bus = bus_from_args(args)
    except MrtmError as exc:
        print(f"mrtm-team: {exc}", file=sys.stderr)
        return 2
    if args.command == "call":
        if not args.method:
            parser.error("call needs Interface.method")
        return call(bus, args.method, args.args, max(args.wait, 2.0), args.deadline)
    if args.command in ("forget", "holders"):
        if args.command == "forget" and not args.method:
            parser.error("forget needs VISITOR (a visitor's id, as mrtm-team holders lists, "
                         "or their return code)")
        visitor = args.method or ""
        if args.command == "forget" and returncodes.parse(visitor) is not None:
            if not bus.key:          # a code stands for a pseudonym under the team key
                print("mrtm-team: forget CODE needs the team key (--key or --config)",
                      file=sys.stderr)
                return 2
            visitor = returncodes.ReturnCodes(load_key(bus.key)).pseudonym(
                returncodes.parse(visitor))
        return privacy(bus, "forget" if args.command == "forget" else "who",
                       visitor, max(args.wait, 2.0))
    if args.command == "bookings":
        return bookings(bus, max(args.wait, 1.0))
    if args.command in ("record", "mirror", "relay"):
        if not args.method:
            parser.error(f"{args.command} needs {'FILE' if args.command == 'record' else 'URL'}")
        return carry(args.command, bus.url, args.method, args.seconds)
    return list_team(bus, args.wait)


def privacy(bus: Bus, kind: str, visitor: str, wait: float, out=sys.stdout) -> int:
    """forget VISITOR / who: ask every guide, list each answer; 1 when a guide heard from
    on the team bus did not answer."""
    me = f"mrtm-team-{os.getpid()}"
    if bus.roster and bus.identity:
        me = load_identity(bus.identity).name
    opened = bus.open(me)
    transport = opened.transport
    team = TeamListener(transport, me=me, status=True, sealer=opened.sealer)
    rid = f"{me}-{kind}-{int(time.time() * 1000)}"
    answers: dict[str, PrivacyRequest] = {}

    def on_answer(channel, data):
        try:
            got = collab_codec.decode_privacy(data)
        except MrtmError:
            return
        if got.id == rid and (got.kind == "holds" or
                              (got.kind == "forgot" and got.visitor == visitor)):
            answers[got.robot] = got
    transport.subscribe(channels.exactly(channels.PRIVACY), on_answer)
    request = collab_codec.encode_privacy(PrivacyRequest(kind, rid, me, visitor))
    end = time.monotonic() + wait
    while time.monotonic() < end:           # again now and then: a guide heard late
        transport.publish(channels.PRIVACY, request)
        time.sleep(min(0.5, max(0.0, end - time.monotonic())))
    guides = set(team.statuses(max_age_s=10.0))
    transport.close()
    for robot in sorted(guides | set(answers)):
        a = answers.get(robot)
        if a is None:
            what = "NO ANSWER"
        elif kind == "forget":
            what = f"erased {visitor}" if a.held else f"held nothing of {visitor}"
        else:
            what = ", ".join(a.visitors) or "-"
        print(f"{robot:<12} {what}", file=out)
    if not guides and not answers:
        print(f"(no guide answered on {bus.url} within {wait:g} s)", file=out)
    return 1 if guides - set(answers) else 0


def bookings(bus: Bus, wait: float, out=sys.stdout) -> int:
    """The bookings tables the MRTMs send on MRTM_BOOKINGS (asked for by a probe)."""
    me = f"mrtm-team-{os.getpid()}"
    transport = bus.open(me).transport
    tables: dict[str, list[dict]] = {}

    def on_table(channel, data):
        try:
            holder, _, rows = collab_codec.decode_bookings(data)
        except MrtmError:
            return
        tables[holder] = rows
    transport.subscribe(channels.exactly(channels.BOOKINGS), on_table)
    transport.publish(channels.PROBE, codec.encode_probe(me, int(time.time() * 1e6)))
    time.sleep(wait)
    transport.close()
    print(f"{'HOLDER':<8} {'BOOKING':<18} {'METHOD':<20} {'PLACE':<14} {'ROBOT':<8} "
          f"{'STATE':<10} WHY", file=out)
    for holder, rows in sorted(tables.items()):
        for r in rows:
            print(f"{holder:<8} {r['id']:<18} {r['method']:<20} {r['place'] or '-':<14} "
                  f"{r['robot']:<8} {r['state']:<10} {r['reason'] or '-'}", file=out)
    if not any(tables.values()):
        print(f"(no booking kept on {bus.url}: none heard within {wait:g} s)", file=out)
    return 0


def carry(command: str, bus: str, target: str, seconds: float | None) -> int:
    """record / mirror / relay until Ctrl-C, SIGTERM or ``seconds``: the bare transport,
    the messages as they travel (no key needed)."""
    from mrtm.lcmbus.record import Recorder, mirror
    from mrtm.teambus.relay import Relay
    from mrtm.teambus.transports import check_url, open_transport

    try:
        if command != "record":
            check_url(target)
        team = open_transport(bus)
        if command == "record":
            work = Recorder(team, target)
            what = f"recording {bus} to {target}"
        elif command == "mirror":
            work = mirror(team, target)
            what = f"mirroring {bus} onto {target}"
        else:
            work = Relay(team, open_transport(target))
            what = f"relaying between {bus} and {target}"
    except (MrtmError, OSError) as exc:
        print(f"mrtm-team: {exc}", file=sys.stderr)
        return 2
    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    print(f"mrtm-team: {what}", flush=True)
    done.wait(seconds)
    work.close()
    team.close()
    counts = getattr(work, "messages", None)
    print(f"mrtm-team: {what}: done, "
          f"{counts if counts is not None else dict(work.counters)} messages", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
