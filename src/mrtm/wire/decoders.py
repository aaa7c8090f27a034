"""The table of every team-bus decoder: which channels it reads, what it returns, what a
signer under the team roster may say with it (``admit``, read by ``mrtm.wire.admission``),
and one valid message of each kind it decodes (for tests, the fuzzer and log readers).

``decode_message(channel, payload)`` decodes any team-bus payload by its channel, as a log
reader (``mrtm.wire.logs``) does; ``DecodeError`` otherwise.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

from mrtm import catalogue
from mrtm.collab import messages as cm
from mrtm.collab.status import (GuideCommand, GuideStatus, Member, Picture, PrivacyRequest,
                                RecordWant, TourRecord)
from mrtm.core.calls import Reply, Request
from mrtm.core.registry import Announce, Position
from mrtm.security.identity import COMMANDERS, RosterEntry
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec
from mrtm.wire.codec import DecodeError, Leaving

__all__ = ["Decoder", "DECODERS", "decoder_for", "decode_message", "samples"]


#: ``admit(kind, value, channel, sender, entry)``: why a message its decoder read may not be
#: taken from ``sender`` (the roster's ``entry`` of the signer), or None.
Admit = Callable[[str, object, str, str, RosterEntry], "str | None"]


@dataclass(frozen=True)
class Decoder:
    """``decode(data, channel)``: the value, or DecodeError (never anything else)."""
    name: str
    channels: str                    # regex of the channels it reads
    decode: Callable[[bytes, str], object]
    encode_samples: Callable[[], list[tuple[str, bytes]]]
    admit: Admit


def _speaks_for(robot: str, sender: str) -> str | None:
    return None if robot == sender else "sender_mismatch"


def _admit_call(kind, value, channel, sender, entry):
    """An announce for its signer, offering what the roster grants it; a request from its
    signer, and one handing a guide visitors' data only from an operator or receptionist; a
    reply or ack by its signer, a reply only for an interface the roster grants it."""
    if kind == "announce":
        robot = value if isinstance(value, Leaving) else value.robot_id
        if robot != sender:
            return "sender_mismatch"
        if not isinstance(value, Leaving) and not value.provides <= entry.interfaces:
            return "not_granted"
    elif kind == "request":
        req = value[0]
        if req.caller != sender:
            return "sender_mismatch"
        if entry.kind not in COMMANDERS and req.qualname == catalogue.VISITOR_HANDOVER:
            return "not_granted"
    elif kind in ("reply", "ack"):
        if value.robot != sender:
            return "sender_mismatch"
        if kind == "reply" and channel.split(".")[-2] not in entry.interfaces:
            return "not_granted"
    return None


def _admit_command(kind, value, channel, sender, entry):
    """Only operators and receptionists command a guide."""
    return None if entry.kind in COMMANDERS else "not_granted"


def _admit_privacy(kind, value, channel, sender, entry):
    """Answers for their signer; erasure and who-holds-whom asked only by operators and
    receptionists; a guide's erasures told only by a guide (or one of those)."""
    if value.robot != sender:
        return "sender_mismatch"
    if value.kind in ("forget", "who") and entry.kind not in COMMANDERS:
        return "not_granted"
    if value.kind == "erased" and entry.kind not in (*COMMANDERS, "companion"):
        return "not_granted"
    return None


def _sample_value(t):
    return {"string": "Office-7412", "sealed": "Ann", "int32": 3, "bool": True,
            "time": 1323000000.5}[t]


def _call_samples() -> list[tuple[str, bytes]]:
    p = channels.TEAM_PREFIX
    out = []
    for m in catalogue.methods():
        args = {f.name: _sample_value(f.type) for f in m.args}
        req = Request("r-1", "tank", "cobot1", m.interface, m.name, args, 1323000099.0)
        out.append((channels.request(p, "cobot1", m.interface, m.name),
                    codec.encode_request(req, codec.wire_fingerprint(m))))
        result = {f.name: _sample_value(f.type) for f in m.returns}
        chan = channels.reply(p, "tank", m.interface, m.name)
        out.append((chan, codec.encode_reply(m, Reply("r-1", "cobot1", 0, "", result))))
        out.append((chan, codec.encode_reply(m, Reply("r-1", "cobot1", 9, "busy", {}))))
    out.append((channels.ack(p, "tank"), codec.encode_ack("r-1", "cobot1")))
    out.append((channels.ack(p, "tank"), codec.encode_ack("r-2", "cobot1", 3, "no method")))
    a = Announce("cobot1", "companion", frozenset({"Escort", "Navigation"}), True,
                 Position("Elevator-1", 7, 1.5, -2.0), 4, 6.0, codec.wire_fingerprints(),
                 catalogue.catalogue_fingerprint())
    out.append((channels.ANNOUNCE, codec.encode_announce(a, 1323000000000000)))
    out.append((channels.ANNOUNCE, codec.encode_announce(a, 0, leaving=True)))
    out.append((channels.PROBE, codec.encode_probe("tank", 1323000000000000)))
    return out


def _exchange_samples() -> list[tuple[str, bytes]]:
    common = dict(sender="cobot1", sender_inc=2, to="cobot2", to_inc=1)
    msgs = [cm.Beat(**common, holdings=(("p1", 3), ("p2", 1)), version=7, acked=4,
                    acked_inc=1, entries=(("p1", 3, "cobot1", 2), ("p9", 2, "", 0)),
                    dead=(("cobot3", 5),)),
            cm.ContextRequest(**common, mode=cm.TAKE, rid="q1"),
            cm.Context(**common, holdings=(("p1", 3),), delta=b"@prefix x: <y> .", rid="q1"),
            cm.Give(**common, tid="t1", pid="p1", epoch=3, delta=b"d"),
            cm.Accept(**common, tid="t1", pid="p1", epoch=3),
            cm.Refuse(**common, tid="t1", pid="p1", reason="full"),
            cm.Take(**common, tid="t1", pid="p1", epoch=3),
            cm.Commit(**common, tid="t1", pid="p1", epoch=4),
            cm.Ack(**common, tid="t1", pid="p1", epoch=4)]
    return [(channels.collab("cobot2"), collab_codec.encode(m)) for m in msgs]


_MEMBER = Member("p1", "Ann", "34", "BE", "Ghent", ("robots",), 0.5, picture="k1")


def _status_samples() -> list[tuple[str, bytes]]:
    s = GuideStatus("cobot1", 5, "robots", "Office-7412", "Elevator-1", 7, (_MEMBER,), 3,
                    ("robots",), 1, "cobot1:ab12cd-3")
    return [(channels.STATUS, collab_codec.encode_status(s))]


def _command_samples() -> list[tuple[str, bytes]]:
    return [(channels.command("cobot1"), collab_codec.encode_command(c)) for c in (
        GuideCommand("cobot1", "remove", Member("p1"), (), "c1"),
        GuideCommand("cobot1", "set_topics", None, ("art",), "c2"))]


def _privacy_samples() -> list[tuple[str, bytes]]:
    return [(channels.PRIVACY, collab_codec.encode_privacy(r)) for r in (
        PrivacyRequest("forget", "f1", "operator", "v-0a0b0c0d"),
        PrivacyRequest("forgot", "f1", "cobot1", "v-0a0b0c0d", True),
        PrivacyRequest("who", "w1", "operator"),
        PrivacyRequest("holds", "w1", "cobot1", visitors=("v-0a0b0c0d",)))]


def _record_samples() -> list[tuple[str, bytes]]:
    return [(channels.RECORD, collab_codec.encode_record(r)) for r in (
        TourRecord("cobot1", 3, 1323000000000000, "Office-7412", "robots", "lab_intro",
                   ("p1", "p2")),
        Picture("cobot1", "k1", "data:image/svg+xml;base64,PHN2Zy8+"),
        RecordWant("interface", "cobot1", 2, ("k1",)))]


def _bookings_samples() -> list[tuple[str, bytes]]:
    from mrtm.core.bookings import Booking
    b = Booking("cobot1:a1-1", "Escort.escort", {"room": "Office-7412"}, "cobot2:b2-1",
                "cobot2", 1323000000.0, 1323001800.0, reason="cobot1 was lost",
                tasks=("cobot1:a1-1", "cobot2:b2-1"))
    return [(channels.BOOKINGS, collab_codec.encode_bookings("tank", 1323000000000000, [b]))]


def _content_samples() -> list[tuple[str, bytes]]:
    from mrtm.kb.changes import ContentChange, ContentHave
    turtle = ('@prefix gt: <http://example.org/mrtm/guided_tour#> . '
              '@prefix : <http://example.org/mrtm/data#> . :Lab a gt:Content ; '
              'gt:onLocation :Office-7412 ; gt:hasMetadata gt:research , gt:introduction ; '
              'gt:tourInformation "The lab."@en .')
    return [(channels.CONTENT, collab_codec.encode_content(m)) for m in (
        ContentChange("gates", "op1", 2, 1323000000000000, turtle, ("Old_lab",), bytes(64)),
        ContentHave("cobot1", (("op1", 2),)), ContentHave("op1", (), ask=True))]


def _admit_content(kind, value, channel, sender, entry):
    """A have or an ask for its signer; a change from anyone, by its author's signature
    (checked by each guide: ``mrtm.kb.changes.roster_verifier``)."""
    from mrtm.kb.changes import ContentHave
    return _speaks_for(value.robot, sender) if isinstance(value, ContentHave) else None


#: Every decoder of the team bus, by the channels it reads.
DECODERS: tuple[Decoder, ...] = (
    Decoder("call", channels.CALLS,
            lambda data, channel: codec.decode(data, channel), _call_samples, _admit_call),
    Decoder("collab", re.escape(channels.COLLAB_PREFIX) + ".*",
            lambda data, channel: collab_codec.decode(data), _exchange_samples,
            lambda kind, value, channel, sender, entry: _speaks_for(value.sender, sender)),
    Decoder("guide_status", re.escape(channels.STATUS),
            lambda data, channel: collab_codec.decode_status(data), _status_samples,
            lambda kind, value, channel, sender, entry: _speaks_for(value.robot, sender)),
    Decoder("guide_command", re.escape(channels.COMMAND_PREFIX) + ".*",
            lambda data, channel: collab_codec.decode_command(data), _command_samples,
            _admit_command),
    Decoder("privacy", re.escape(channels.PRIVACY),
            lambda data, channel: collab_codec.decode_privacy(data), _privacy_samples,
            _admit_privacy),
    Decoder("guide_record", re.escape(channels.RECORD),
            lambda data, channel: collab_codec.decode_record(data), _record_samples,
            lambda kind, value, channel, sender, entry: _speaks_for(value.robot, sender)),
    Decoder("bookings", re.escape(channels.BOOKINGS),
            lambda data, channel: collab_codec.decode_bookings(data), _bookings_samples,
            lambda kind, value, channel, sender, entry: _speaks_for(value[0], sender)),
    Decoder("content", re.escape(channels.CONTENT),
            lambda data, channel: collab_codec.decode_content(data), _content_samples,
            _admit_content),
)


def decoder_for(channel: str) -> Decoder | None:
    return next((d for d in DECODERS if re.fullmatch(d.channels, channel)), None)


def decode_message(channel: str, payload: bytes) -> tuple[str, object]:
    """``(kind, value)`` of a team-bus payload (the envelope already opened): ``kind`` is
    the codec's kind for calls ("request", "announce" ...), else the decoder's name with the
    message's type for the exchange ("collab:Give"). DecodeError otherwise."""
    decoder = decoder_for(channel)
    if decoder is None:
        raise DecodeError("unknown_channel", f"no team-bus message travels on {channel[:80]!r}")
    value = decoder.decode(payload, channel)
    if decoder.name == "call":
        return value
    if decoder.name == "collab":
        return f"collab:{type(value).__name__}", value
    return decoder.name, value


def samples() -> list[tuple[str, bytes]]:
    """``(channel, payload)``: a valid message of every kind every decoder reads."""
    return [s for d in DECODERS for s in d.encode_samples()]
