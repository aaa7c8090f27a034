"""The participant-exchange messages, guide status, operator commands and the guides'
records as LCM structs (``collab_t``, ``guide_status_t``, ``guide_command_t``,
``guide_record_t``); their channels are in ``mrtm.teambus.channels``.

Every function takes a ``sealer`` (``mrtm.security.privacy.Sealer``, or None for a team bus
without a key): participants' profiles and knowledge deltas are sealed on the way out and
opened on the way in. Decoded without the sealer, a sealed profile reads empty and a sealed
delta as its ciphertext (what a recorder or lcm-spy sees).
"""
from __future__ import annotations

import dataclasses
import json
import math

import mrtm_lcm
from mrtm.collab import messages as msgs
from mrtm.collab.status import (COMMANDS, MAX_ERASED, PRIVACY_KINDS, GuideCommand,
                                GuideStatus, Member, Picture, PrivacyRequest, RecordWant,
                                TourRecord)
from mrtm.core.errors import BadArguments, clip
from mrtm.wire.codec import DecodeError, decode_exact
from mrtm.security.privacy import Unsealable
from mrtm.visitor_profile import PROFILE, check_picture

__all__ = ["encode", "decode", "Member", "GuideStatus", "encode_status", "decode_status",
           "GuideCommand", "encode_command", "decode_command", "COMMANDS", "encode_privacy",
           "decode_privacy", "encode_record", "decode_record", "encode_bookings",
           "decode_bookings", "encode_content", "decode_content"]

KINDS = {cls.__name__: cls for cls in (msgs.Beat, msgs.ContextRequest, msgs.Context,
                                       msgs.Give, msgs.Accept, msgs.Refuse, msgs.Take,
                                       msgs.Commit, msgs.Ack)}
_MAX_DELTA = 1 << 20


#: The profile a participant carries (sealed), by the profile's one list of fields.
_PROFILE = tuple(f.name for f in PROFILE)
#: The most pictures one want asks for, and the longest record data.
MAX_WANTED = 64
_MAX_RECORD = 48 * 1024


def _aad(*parts: str) -> bytes:
    return "|".join(parts).encode("utf-8", "surrogatepass")


def _member_to_lcm(m: Member, robot: str, sealer):
    out = mrtm_lcm.participant_t()
    out.id, out.coverage = m.id, m.coverage
    profile = {k: list(v) if k == "interests" else v
               for k in _PROFILE if (v := getattr(m, k))}
    if not m.consent:
        profile["consent"] = False
    raw = json.dumps(profile, separators=(",", ":")).encode() if profile else b""
    if sealer is not None and raw:
        out.sealing, raw = 1, sealer.seal("profile", raw, _aad("profile", robot, m.id))
    else:
        out.sealing = 0
    out.profile, out.profile_len = raw, len(raw)
    return out


def _member_from_lcm(raw, robot: str, sealer) -> Member:
    if not math.isfinite(raw.coverage):
        raise DecodeError("malformed", f"coverage of {raw.id[:64]!r} is not a finite number")
    data = bytes(raw.profile)
    if raw.sealing == 1:
        if sealer is None:
            return Member(raw.id, coverage=float(raw.coverage))
        try:
            data = sealer.open("profile", data, _aad("profile", robot, raw.id))
        except Unsealable as exc:
            raise DecodeError("unsealable", f"profile of {raw.id[:64]!r}: {exc}") from None
    elif raw.sealing != 0:
        raise DecodeError("malformed", f"profile sealing {raw.sealing}")
    elif data and sealer is not None:      # a keyed team bus carries it sealed or not at all
        raise DecodeError("unsealed", f"profile of {raw.id[:64]!r} in clear on a keyed team "
                          "bus")
    try:
        profile = json.loads(data) if data else {}
        if not isinstance(profile, dict):
            raise ValueError
        fields = {k: tuple(str(t) for t in profile.get(k, ())) if k == "interests"
                  else str(profile.get(k, "")) for k in _PROFILE}
        return Member(raw.id, coverage=float(raw.coverage),
                      consent=profile.get("consent", True) is not False, **fields)
    except (ValueError, TypeError):
        raise DecodeError("malformed", f"profile of {raw.id[:64]!r} is not a JSON object") \
            from None


def encode_command(c: GuideCommand, sealer=None) -> bytes:
    out = mrtm_lcm.guide_command_t()
    out.robot, out.command, out.id = c.robot, c.command, c.id
    out.participant = _member_to_lcm(c.participant or Member(""), c.robot, sealer)
    out.topics = list(c.topics)
    out.n_topics = len(out.topics)
    return out.encode()


def decode_command(data: bytes, sealer=None) -> GuideCommand:
    raw = _decode_struct(mrtm_lcm.guide_command_t, data)
    if raw.command not in COMMANDS or not raw.robot:
        raise DecodeError("malformed", f"guide command {raw.command!r} for {raw.robot!r}")
    member = _member_from_lcm(raw.participant, raw.robot, sealer) if raw.participant.id \
        else None
    if raw.command in ("admit", "remove") and member is None:
        raise DecodeError("malformed", f"{raw.command} without a participant id")
    return GuideCommand(raw.robot, raw.command, member, tuple(raw.topics), raw.id)


def _decode_struct(cls, data: bytes):
    if len(data) < 8 or bytes(data[:8]) != cls._get_packed_fingerprint():
        raise DecodeError("unknown_type", f"not a {cls.__name__} message")
    return decode_exact(cls, data)


def _delta_aad(kind: str, sender: str, to: str, tid: str, rid: str) -> bytes:
    return _aad("delta", kind, sender, to, tid, rid)


def encode(m: msgs.Message, sealer=None) -> bytes:
    out = mrtm_lcm.collab_t()
    out.kind = type(m).__name__
    for f in dataclasses.fields(m):
        value = getattr(m, f.name)
        if f.name == "holdings":
            out.holding_ids = [p for p, _ in value]
            out.holding_epochs = [int(e) for _, e in value]
            out.n_holdings = len(value)
        elif f.name == "entries":
            out.entry_ids = [e[0] for e in value]
            out.entry_epochs = [int(e[1]) for e in value]
            out.entry_holders = [e[2] for e in value]
            out.entry_incs = [int(e[3]) for e in value]
            out.n_entries = len(value)
        elif f.name == "dead":
            out.dead_robots = [r for r, _ in value]
            out.dead_incs = [int(i) for _, i in value]
            out.n_dead = len(value)
        elif f.name != "delta":
            setattr(out, f.name, value)
    delta = bytes(getattr(m, "delta", b""))
    out.sealing = 0
    if delta and sealer is not None:
        out.sealing = 1
        delta = sealer.seal("delta", delta, _delta_aad(out.kind, out.sender, out.to,
                                                        out.tid, out.rid))
    out.delta, out.delta_len = delta, len(delta)
    return out.encode()


def decode(data: bytes, sealer=None) -> msgs.Message:
    """A collaboration message; DecodeError (with a reason) for anything else."""
    raw = _decode_struct(mrtm_lcm.collab_t, data)
    cls = KINDS.get(raw.kind)
    if cls is None:
        raise DecodeError("malformed", f"unknown collaboration message kind {raw.kind!r}")
    if not raw.sender or not raw.to or raw.delta_len > _MAX_DELTA:
        raise DecodeError("malformed", f"{raw.kind} without sender/receiver or oversized")
    delta = bytes(raw.delta)
    if raw.sealing == 1 and sealer is not None:
        try:
            delta = sealer.open("delta", delta, _delta_aad(raw.kind, raw.sender, raw.to,
                                                            raw.tid, raw.rid))
        except Unsealable as exc:
            raise DecodeError("unsealable", f"{raw.kind} from {raw.sender[:64]}: {exc}") \
                from None
    elif raw.sealing not in (0, 1):
        raise DecodeError("malformed", f"delta sealing {raw.sealing}")
    values = {}
    for f in dataclasses.fields(cls):
        if f.name == "holdings":
            values[f.name] = tuple(zip(raw.holding_ids, raw.holding_epochs))
        elif f.name == "entries":
            values[f.name] = tuple(zip(raw.entry_ids, raw.entry_epochs, raw.entry_holders,
                                       raw.entry_incs))
        elif f.name == "dead":
            values[f.name] = tuple(zip(raw.dead_robots, raw.dead_incs))
        elif f.name == "delta":
            values[f.name] = delta
        else:
            values[f.name] = getattr(raw, f.name)
    return cls(**values)


def encode_status(s: GuideStatus, sealer=None) -> bytes:
    out = mrtm_lcm.guide_status_t()
    for f in dataclasses.fields(s):
        if f.name not in ("group", "topics", "joining"):
            setattr(out, f.name, getattr(s, f.name))
    out.group = [_member_to_lcm(m, s.robot, sealer) for m in s.group]
    out.n_group = len(out.group)
    out.topics = list(s.topics)
    out.n_topics = len(out.topics)
    out.joining = list(s.joining)
    out.n_joining = len(out.joining)
    return out.encode()


def decode_status(data: bytes, sealer=None) -> GuideStatus:
    raw = _decode_struct(mrtm_lcm.guide_status_t, data)
    if not raw.robot:
        raise DecodeError("malformed", "guide status without a robot")
    return GuideStatus(raw.robot, raw.utime, raw.topic, raw.location, raw.next_location,
                       raw.floor, tuple(_member_from_lcm(m, raw.robot, sealer)
                                        for m in raw.group),
                       raw.told, tuple(raw.topics), raw.transfers_in, raw.tour,
                       tuple(raw.joining))


def encode_privacy(r: PrivacyRequest) -> bytes:
    out = mrtm_lcm.privacy_t()
    out.kind, out.id, out.robot, out.visitor, out.held = r.kind, r.id, r.robot, r.visitor, \
        r.held
    out.visitors = list(r.visitors)
    out.n_visitors = len(out.visitors)
    return out.encode()


def decode_privacy(data: bytes, sealer=None) -> PrivacyRequest:
    raw = _decode_struct(mrtm_lcm.privacy_t, data)
    if raw.kind not in PRIVACY_KINDS or not raw.robot or not raw.id:
        raise DecodeError("malformed", f"privacy message {raw.kind[:32]!r} without robot or id")
    if raw.kind in ("forget", "forgot") and not raw.visitor:
        raise DecodeError("malformed", f"{raw.kind} without a visitor")
    if raw.kind == "erased" and not 0 < raw.n_visitors <= MAX_ERASED:
        raise DecodeError("malformed", f"erased with {raw.n_visitors} visitors")
    return PrivacyRequest(raw.kind, raw.id, raw.robot, raw.visitor, raw.held,
                          tuple(raw.visitors))


def _seal_data(raw: bytes, aad: bytes, sealer) -> tuple[int, bytes]:
    if sealer is not None and raw:
        return 1, sealer.seal("profile", raw, aad)
    return 0, raw


def _open_data(raw, aad: bytes, sealer, what: str) -> bytes | None:
    """The data of a record: None when it is sealed and there is no key to open it."""
    data = bytes(raw.data)
    if raw.sealing == 0:
        if data and sealer is not None:     # a keyed team bus carries it sealed or not at all
            raise DecodeError("unsealed", f"{what} in clear on a keyed team bus")
        return data
    if raw.sealing != 1:
        raise DecodeError("malformed", f"record sealing {raw.sealing}")
    if sealer is None:
        return None
    try:
        return sealer.open("profile", data, aad)
    except Unsealable as exc:
        raise DecodeError("unsealable", f"{what}: {exc}") from None


def encode_record(r: TourRecord | Picture | RecordWant, sealer=None) -> bytes:
    out = mrtm_lcm.guide_record_t()
    out.robot, out.pictures, raw, aad = r.robot, [], b"", b""
    if isinstance(r, TourRecord):
        out.kind, out.seq, out.utime = "tour", r.seq, r.utime
        out.place, out.topic, out.content = r.place, r.topic, r.content
        raw, aad = json.dumps(list(r.members)).encode(), _aad("tour", r.robot, str(r.seq))
    elif isinstance(r, Picture):
        out.kind, out.pictures = "picture", [r.key]
        raw, aad = r.data.encode(), _aad("picture", r.key)
    else:
        out.kind, out.asked, out.seq = "want", r.asked, r.since
        out.pictures = list(r.pictures[:MAX_WANTED])
    out.n_pictures = len(out.pictures)
    out.sealing, out.data = _seal_data(raw, aad, sealer)
    out.data_len = len(out.data)
    return out.encode()


def decode_record(data: bytes, sealer=None) -> TourRecord | Picture | RecordWant:
    """A tour record (without a key its members read empty), a picture (its data empty
    without a key) or a want; DecodeError otherwise."""
    raw = _decode_struct(mrtm_lcm.guide_record_t, data)
    if not raw.robot or raw.data_len > _MAX_RECORD:
        raise DecodeError("malformed", f"guide record {raw.kind[:16]!r} without a robot, "
                          "or oversized")
    if raw.kind == "want":
        if raw.n_pictures > MAX_WANTED:
            raise DecodeError("malformed", f"a want of {raw.n_pictures} pictures")
        return RecordWant(raw.robot, raw.asked, raw.seq, tuple(raw.pictures))
    if raw.kind == "picture":
        if raw.n_pictures != 1 or not raw.pictures[0]:
            raise DecodeError("malformed", "a picture without its key")
        opened = _open_data(raw, _aad("picture", raw.pictures[0]), sealer, "picture")
        try:
            text = (opened or b"").decode("ascii")
            # the check registration makes: a picture from the bus is an image, or nothing
            return Picture(raw.robot, raw.pictures[0], check_picture(text) if text else "")
        except UnicodeDecodeError:
            raise DecodeError("malformed", "a picture that is not a data: URI") from None
        except BadArguments as exc:
            raise DecodeError("malformed", f"picture: {exc}") from None
    if raw.kind != "tour":
        raise DecodeError("malformed", f"guide record of kind {raw.kind[:16]!r}")
    opened = _open_data(raw, _aad("tour", raw.robot, str(raw.seq)), sealer,
                        f"tour record {raw.seq} of {raw.robot[:64]}")
    try:
        members = json.loads(opened) if opened else []
        if not isinstance(members, list) or not all(isinstance(m, str) for m in members):
            raise ValueError
    except ValueError:
        raise DecodeError("malformed", "tour record members are not a JSON list of ids") \
            from None
    return TourRecord(raw.robot, raw.seq, raw.utime, raw.place, raw.topic, raw.content,
                      tuple(members))


def encode_bookings(holder: str, utime: int, rows) -> bytes:
    """The bookings table of ``holder`` (``mrtm.core.bookings.Booking`` rows)."""
    out = mrtm_lcm.bookings_t()
    out.holder, out.utime = holder, utime
    out.bookings = []
    for b in rows:
        item = mrtm_lcm.booking_t()
        item.id, item.method, item.place, item.task, item.robot = (b.id, b.qualname, b.place,
                                                                   b.task, b.robot)
        item.state, item.reason = b.state, clip(b.reason, 300)
        item.start_utime, item.end_utime = int(b.start * 1e6), int(b.end * 1e6)
        item.tasks = list(b.tasks)[-16:]
        item.n_tasks = len(item.tasks)
        out.bookings.append(item)
    out.n_bookings = len(out.bookings)
    return out.encode()


def decode_bookings(data: bytes, sealer=None) -> tuple[str, int, list[dict]]:
    """``(holder, utime, rows)``; each row a dict of the booking_t fields."""
    raw = _decode_struct(mrtm_lcm.bookings_t, data)
    if not raw.holder:
        raise DecodeError("malformed", "bookings without a holder")
    rows = [dict(id=b.id, method=b.method, place=b.place, task=b.task, robot=b.robot,
                 state=b.state, reason=b.reason, start=b.start_utime / 1e6,
                 end=b.end_utime / 1e6, tasks=tuple(b.tasks)) for b in raw.bookings]
    return raw.holder, raw.utime, rows


#: The most authors a content have names.
MAX_AUTHORS = 256


def encode_content(m) -> bytes:
    """A content change, have or ask (``mrtm.kb.changes``)."""
    from mrtm.kb.changes import ContentChange
    out = mrtm_lcm.content_t()
    out.team = out.author = ""
    out.seq = out.utime = 0
    out.turtle, out.retired, out.signature, out.authors, out.seqs = b"", [], b"", [], []
    if isinstance(m, ContentChange):
        out.robot, out.kind = m.author, "change"
        out.team, out.author, out.seq, out.utime = m.team, m.author, m.seq, m.utime
        out.turtle, out.retired, out.signature = m.turtle.encode(), list(m.retire), m.signature
    else:
        out.robot, out.kind = m.robot, "ask" if m.ask else "have"
        out.authors = [a for a, _ in m.version]
        out.seqs = [s for _, s in m.version]
    out.turtle_len, out.n_retired = len(out.turtle), len(out.retired)
    out.signature_len, out.n_authors = len(out.signature), len(out.authors)
    return out.encode()


def decode_content(data: bytes, sealer=None):
    """A ``ContentChange`` or a ``ContentHave``; DecodeError otherwise (its Turtle not
    UTF-8, sizes out of range). The message's ``robot`` (who sent or passed on a change)
    is not kept: a change is its author's, by its signature."""
    from mrtm.core.ids import ID
    from mrtm.kb.changes import MAX_RETIRED, MAX_TURTLE_BYTES, ContentChange, ContentHave
    raw = _decode_struct(mrtm_lcm.content_t, data)
    if not ID.fullmatch(raw.robot):
        raise DecodeError("malformed", "content message without a robot")
    if raw.kind in ("have", "ask"):
        if raw.n_authors > MAX_AUTHORS or not all(ID.fullmatch(a) for a in raw.authors) \
                or not all(s > 0 for s in raw.seqs):
            raise DecodeError("malformed", f"content {raw.kind} with bad authors or seqs")
        return ContentHave(raw.robot, tuple(sorted(zip(raw.authors, raw.seqs))),
                           raw.kind == "ask")
    if raw.kind != "change":
        raise DecodeError("malformed", f"content message of kind {raw.kind[:16]!r}")
    if not ID.fullmatch(raw.author) or not ID.fullmatch(raw.team) or raw.seq < 1 \
            or raw.signature_len != 64 or raw.turtle_len > MAX_TURTLE_BYTES \
            or raw.n_retired > MAX_RETIRED or not all(ID.fullmatch(r) for r in raw.retired):
        raise DecodeError("malformed", "content change with a bad author, team, seq, "
                          "signature or size")
    try:
        turtle = bytes(raw.turtle).decode("utf-8")
    except UnicodeDecodeError:
        raise DecodeError("malformed", "content change whose Turtle is not UTF-8") from None
    return ContentChange(raw.team, raw.author, raw.seq, raw.utime, turtle,
                         tuple(raw.retired), bytes(raw.signature))
