"""``mrtm-keygen``: the team's secrets and identities, each written with mode 0600.

  mrtm-keygen PATH [--force]              a team key or an operator secret (32 random bytes)
  mrtm-keygen authority FILE              the team authority's key: it signs the roster;
                                          keep it off the robots
  mrtm-keygen robot NAME FILE             a robot's identity (its name and Ed25519 key);
                                          prints its public key
  mrtm-keygen roster ROSTER --authority FILE add NAME --kind KIND --identity FILE
                                          [--interfaces Escort,Navigation] [--team NAME]
  mrtm-keygen roster ROSTER --authority FILE revoke NAME
                                          a new version of the roster, signed
  mrtm-keygen team DIR --member NAME:KIND[:Iface,Iface] ...
                                          a whole team: DIR/team.key, DIR/authority.key,
                                          DIR/NAME.id for each member, DIR/roster.json
  mrtm-keygen tls DIR --member NAME:HOST[,HOST] ...
                                          certificates for the team bus on Zenoh over
                                          TLS (zenoh:?tls=DIR/NAME): DIR/ca.key (keep it
                                          off the robots) and DIR/NAME/ for each robot
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mrtm.core.errors import MrtmError
from mrtm.security.identity import (KINDS, Roster, load_identity, load_roster, make_team,
                                   public_hex, write_identity)
from mrtm.security.keys import generate_key
from mrtm.security.tls import make_tls

__all__ = ["main"]

_COMMANDS = ("authority", "robot", "roster", "team", "tls")


def _roster(args) -> int:
    authority = load_identity(args.authority)
    path = Path(args.roster)
    if path.exists():
        old = load_roster(path)
        if public_hex(old.authority) != authority.public:
            raise MrtmError(f"{path} is signed by another authority than {args.authority}")
        team, version, members = old.team, old.version + 1, old.members()
    else:
        team, version, members = args.team, 1, {}
    if args.action == "add":
        if args.kind not in KINDS:
            raise MrtmError(f"--kind: one of {', '.join(KINDS)}")
        ident = load_identity(args.identity)
        if ident.name != args.name:
            raise MrtmError(f"{args.identity} is the identity of {ident.name}, not {args.name}")
        members[args.name] = {"kind": args.kind, "key": ident.public, "interfaces": [
            i for i in (args.interfaces or "").split(",") if i]}
    else:
        if members.pop(args.name, None) is None:
            raise MrtmError(f"{args.name} is not in {path}")
    roster = Roster.make(team, version, authority.key, members)
    path.write_bytes(roster.to_json())
    print(f"wrote {path}: {team} v{version}, {len(members)} members")
    return 0


def _team(args) -> int:
    members = {}
    for spec in args.member:
        name, _, rest = spec.partition(":")
        kind, _, ifaces = rest.partition(":")
        if kind not in KINDS:
            raise MrtmError(f"--member {spec}: NAME:KIND[:Iface,Iface], KIND one of "
                            f"{', '.join(KINDS)}")
        members[name] = (kind, tuple(i for i in ifaces.split(",") if i))
    path = make_team(args.folder, members, args.team, args.force)
    print(f"wrote the team's key, authority, {len(members)} identities and {path}")
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if argv[:1] and argv[0] in _COMMANDS:
            return _command(argv)
        parser = argparse.ArgumentParser(prog="mrtm-keygen", description=__doc__,
                                         formatter_class=argparse.RawDescriptionHelpFormatter)
        parser.add_argument("path", metavar="PATH")
        parser.add_argument("--force", action="store_true", help="replace an existing file")
        args = parser.parse_args(argv)
        generate_key(args.path, overwrite=args.force)
        print(f"wrote a key to {args.path} (mode 0600)")
        return 0
    except FileExistsError as exc:
        print(f"mrtm-keygen: {exc.filename} exists; use --force to replace it", file=sys.stderr)
    except OSError as exc:
        print(f"mrtm-keygen: {exc.filename}: {exc.strerror}", file=sys.stderr)
    except MrtmError as exc:
        print(f"mrtm-keygen: {exc}", file=sys.stderr)
    return 1


def _command(argv) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-keygen", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    a = sub.add_parser("authority", help="the team authority's key")
    a.add_argument("file")
    a.add_argument("--force", action="store_true")
    r = sub.add_parser("robot", help="a robot's identity")
    r.add_argument("name")
    r.add_argument("file")
    r.add_argument("--force", action="store_true")
    ro = sub.add_parser("roster", help="add to or revoke from the team roster")
    ro.add_argument("roster")
    ro.add_argument("--authority", required=True)
    ro.add_argument("--team", default="team", help="a new roster's team name")
    ro.add_argument("action", choices=("add", "revoke"))
    ro.add_argument("name")
    ro.add_argument("--kind")
    ro.add_argument("--identity", help="add: the member's identity file (its public key)")
    ro.add_argument("--interfaces", help="add: what it may provide, comma-separated")
    t = sub.add_parser("team", help="every secret of a team at once")
    t.add_argument("folder")
    t.add_argument("--member", action="append", required=True)
    t.add_argument("--team", default="team")
    t.add_argument("--force", action="store_true")
    s = sub.add_parser("tls", help="certificates for Zenoh over TLS, mutually authenticated")
    s.add_argument("folder")
    s.add_argument("--member", action="append", required=True, help="NAME:HOST[,HOST]")
    s.add_argument("--team", default="team")
    s.add_argument("--force", action="store_true")
    args = parser.parse_args(argv)
    if args.command == "tls":
        members = {}
        for spec in args.member:
            name, _, hosts = spec.partition(":")
            members[name] = tuple(h for h in hosts.split(",") if h)
        make_tls(args.folder, members, args.team, args.force)
        print(f"wrote the team CA to {args.folder} (keep ca.key off the robots) and "
              + ", ".join(f"{args.folder}/{n}/" for n in members) + " (mode 0600)")
        return 0
    if args.command == "authority":
        write_identity(args.file, "authority", args.force)
        print(f"wrote the team authority's key to {args.file} (mode 0600): keep it off the "
              "robots")
        return 0
    if args.command == "robot":
        ident = write_identity(args.file, args.name, args.force)
        print(f"wrote {args.name}'s identity to {args.file} (mode 0600); public key "
              f"{ident.public}")
        return 0
    if args.command == "roster":
        if args.action == "add" and not (args.kind and args.identity):
            parser.error("roster add needs --kind and --identity")
        return _roster(args)
    return _team(args)


if __name__ == "__main__":
    sys.exit(main())
