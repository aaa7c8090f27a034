"""An operator publishes a content change to the guides (``mrtm-kb publish``, and the Robot
Guide Interface's content form): the change is numbered from what the guides have, signed
with the operator's identity, and sent until every guide that answered has it.

  mrtm-kb publish [FILE.ttl] [--retire ID ...] --config FILE | --bus URL --key FILE
                  --roster FILE --identity OPERATOR.id [--building FILE] [--wait S]

Exit status 0 when every guide that answered has the change, 1 when one did not take it
in time (named) or none answered, 2 on a change or a setting that cannot be used.
"""
from __future__ import annotations

import argparse
import sys
import threading
import time
from dataclasses import dataclass

from mrtm.core.errors import MrtmError
from mrtm.kb.changes import (REFUSALS, ChangeError, ContentChange, ContentHave, check_items,
                             next_seq)
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec

__all__ = ["ContentPublisher", "Published", "main"]

#: Seconds to wait for the guides to say what they have, after the first answer.
ANSWERS_S = 0.6
#: Seconds between two sends of a change not yet taken by every guide.
RESEND_S = 1.0


@dataclass(frozen=True)
class Published:
    change: ContentChange
    items: frozenset[str]
    taken_by: tuple[str, ...]
    missing: tuple[str, ...]

    def text(self) -> str:
        c = self.change
        out = (f"published {c.summary()}: {len(self.items)} item(s) described, "
               f"{len(c.retire)} retired; taken by "
               f"{', '.join(self.taken_by) or 'no guide'}")
        if self.missing:
            out += f"; NOT taken by {', '.join(self.missing)} (see its log)"
        return out


class ContentPublisher:
    """Publishes changes as ``identity`` (an operator's ``Identity``) on ``transport`` (a
    team bus under the roster ``holder``, a ``RosterHolder``); ``places``: the building's
    places, to check a change against before it goes."""

    def __init__(self, transport, identity, holder, places=None):
        if holder is None:
            raise ChangeError(f"cannot publish content: {REFUSALS['no_roster']}")
        entry = holder.entry(identity.name)
        if entry is None or entry.kind != "operator":
            raise ChangeError(f"cannot publish content as {identity.name}: "
                              f"{REFUSALS['not_operator']}")
        self.transport, self.identity, self.holder, self.places = (transport, identity,
                                                                   holder, places)
        self._haves: dict[str, ContentHave] = {}
        self._heard = threading.Condition()
        transport.subscribe(channels.exactly(channels.CONTENT), self._on_content)

    def _on_content(self, channel, data) -> None:
        try:
            msg = collab_codec.decode_content(data)
        except codec.DecodeError as exc:
            self.transport.counters.drop(exc.reason)
            return
        if isinstance(msg, ContentHave) and not msg.ask and msg.robot != self.identity.name:
            with self._heard:
                self._haves[msg.robot] = msg
                self._heard.notify_all()

    def haves(self, wait_s: float) -> dict[str, ContentHave]:
        """What each guide says it has: asked, then heard for ``ANSWERS_S`` after the first
        answer (``wait_s`` at most without one)."""
        with self._heard:
            self._haves.clear()
        self.transport.publish(channels.CONTENT, collab_codec.encode_content(
            ContentHave(self.identity.name, ask=True)))
        with self._heard:
            answered = self._heard.wait_for(lambda: self._haves, wait_s)
        time.sleep(ANSWERS_S if answered else 0)
        with self._heard:
            return dict(self._haves)

    def _lacking(self, guides, change: ContentChange) -> set[str]:
        """Those of ``guides`` whose latest have lacks ``change`` (under ``_heard``)."""
        return {g for g in guides
                if dict(self._haves[g].version).get(change.author, 0) < change.seq}

    def publish(self, turtle: str, retire=(), wait_s: float = 5.0) -> Published:
        """Check, number, sign and send a change; return once every guide that answered has
        it, or after ``wait_s``. ChangeError for a change that is not content, or when no
        guide answers."""
        retire = tuple(retire)
        items, _ = check_items(turtle, self.places, retire)
        guides = self.haves(min(wait_s, 3.0))
        if not guides:
            raise ChangeError("no guide answered on the team bus within "
                              f"{min(wait_s, 3.0):g} s: nobody to take the change (are the "
                              "guides up, on this bus?)")
        seq = next_seq(self.identity.name, guides.values())
        change = ContentChange(self.holder.roster.team, self.identity.name, seq,
                               int(time.time() * 1e6), turtle, retire).signed(self.identity)
        data = collab_codec.encode_content(change)
        end = time.monotonic() + wait_s
        while True:
            self.transport.publish(channels.CONTENT, data)
            with self._heard:
                self._heard.wait_for(lambda: not self._lacking(guides, change),
                                     max(0.0, min(RESEND_S, end - time.monotonic())))
                waiting = self._lacking(guides, change)
            if not waiting or time.monotonic() >= end:
                break
        return Published(change, items, tuple(sorted(set(guides) - waiting)),
                         tuple(sorted(waiting)))


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mrtm-kb publish",
                                description="Publish a content change to the guides.",
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__)
    p.add_argument("file", nargs="?", metavar="FILE.ttl",
                   help="the items to add or replace (whole items), in Turtle")
    p.add_argument("--retire", action="append", default=[], metavar="ID",
                   help="an item no guide tells again (repeatable)")
    p.add_argument("--config", help="take the team bus, key and roster from this config")
    p.add_argument("--bus", help="team-bus URL")
    p.add_argument("--key", help="team key file")
    p.add_argument("--roster", help="the team roster")
    p.add_argument("--identity", required=True, help="the operator's identity file")
    p.add_argument("--building", help="building YAML to check places against (default: "
                   "the package's config/building.yaml)")
    p.add_argument("--wait", type=float, default=5.0,
                   help="seconds to wait for every guide to take it (5)")
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    from mrtm.paths import config_path
    from mrtm.robot.building import Building
    from mrtm.robot.distances import BuildingDistances
    from mrtm.security.identity import load_identity
    from mrtm.tools.team import bus_from_args
    if not args.file and not args.retire:
        print("mrtm-kb publish: nothing to publish: give FILE.ttl, --retire ID, or both",
              file=sys.stderr)
        return 2
    args.config = args.config or None
    try:
        bus = bus_from_args(args)
        identity = load_identity(args.identity)
        turtle = ""
        if args.file:
            with open(args.file, encoding="utf-8") as f:
                turtle = f.read()
        places = BuildingDistances(Building.from_yaml(args.building
                                                      or config_path("building.yaml")))
        opened = bus.open(identity.name)
    except (MrtmError, OSError, UnicodeDecodeError) as exc:
        print(f"mrtm-kb publish: {exc}", file=sys.stderr)
        return 2
    try:
        publisher = ContentPublisher(opened.transport, identity, opened.roster, places)
        done = publisher.publish(turtle, args.retire, args.wait)
    except ChangeError as exc:
        print(f"mrtm-kb publish: {exc}", file=sys.stderr)
        return 1 if "no guide answered" in str(exc) else 2
    finally:
        opened.close()
    print(done.text())
    return 1 if done.missing else 0
