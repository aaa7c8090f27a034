"""The participant-exchange messages, guide status and operator commands as LCM structs
(``collab_t``, ``guide_status_t``, ``guide_command_t``); their channels are in
``mrtm.teambus.channels``."""
from __future__ import annotations

import dataclasses

import mrtm_lcm
from mrtm.collab import messages as msgs
from mrtm.collab.status import COMMANDS, GuideCommand, GuideStatus, Member
from mrtm.teambus.codec import DecodeError, decode_exact

__all__ = ["encode", "decode", "Member", "GuideStatus", "encode_status", "decode_status",
           "GuideCommand", "encode_command", "decode_command", "COMMANDS"]

KINDS = {cls.__name__: cls for cls in (msgs.Beat, msgs.ContextRequest, msgs.Context,
                                       msgs.Give, msgs.Accept, msgs.Refuse, msgs.Take,
                                       msgs.Commit, msgs.Ack)}
_MAX_DELTA = 1 << 20


def _member_to_lcm(m: Member):
    out = mrtm_lcm.participant_t()
    out.id, out.name, out.age, out.origin, out.city = m.id, m.name, m.age, m.origin, m.city
    out.interests = list(m.interests)
    out.n_interests = len(out.interests)
    out.coverage = m.coverage
    return out


def _member_from_lcm(raw) -> Member:
    return Member(raw.id, raw.name, raw.age, raw.origin, raw.city, tuple(raw.interests),
                  float(raw.coverage))


def encode_command(c: GuideCommand) -> bytes:
    out = mrtm_lcm.guide_command_t()
    out.robot, out.command, out.id = c.robot, c.command, c.id
    out.participant = _member_to_lcm(c.participant or Member(""))
    out.topics = list(c.topics)
    out.n_topics = len(out.topics)
    return out.encode()


def decode_command(data: bytes) -> GuideCommand:
    raw = _decode_struct(mrtm_lcm.guide_command_t, data)
    if raw.command not in COMMANDS or not raw.robot:
        raise DecodeError("malformed", f"guide command {raw.command!r} for {raw.robot!r}")
    member = _member_from_lcm(raw.participant) if raw.participant.id else None
    if raw.command in ("admit", "remove") and member is None:
        raise DecodeError("malformed", f"{raw.command} without a participant id")
    return GuideCommand(raw.robot, raw.command, member, tuple(raw.topics), raw.id)


def _decode_struct(cls, data: bytes):
    if len(data) < 8 or bytes(data[:8]) != cls._get_packed_fingerprint():
        raise DecodeError("unknown_type", f"not a {cls.__name__} message")
    return decode_exact(cls, data)


def encode(m: msgs.Message) -> bytes:
    out = mrtm_lcm.collab_t()
    out.kind = type(m).__name__
    for f in dataclasses.fields(m):
        value = getattr(m, f.name)
        if f.name == "holdings":
            out.holding_ids = [p for p, _ in value]
            out.holding_epochs = [int(e) for _, e in value]
            out.n_holdings = len(value)
        elif f.name == "delta":
            out.delta = bytes(value)
            out.delta_len = len(value)
        else:
            setattr(out, f.name, value)
    return out.encode()


def decode(data: bytes) -> msgs.Message:
    """A collaboration message; DecodeError (with a reason) for anything else."""
    raw = _decode_struct(mrtm_lcm.collab_t, data)
    cls = KINDS.get(raw.kind)
    if cls is None:
        raise DecodeError("malformed", f"unknown collaboration message kind {raw.kind!r}")
    if not raw.sender or not raw.to or raw.delta_len > _MAX_DELTA:
        raise DecodeError("malformed", f"{raw.kind} without sender/receiver or oversized")
    values = {}
    for f in dataclasses.fields(cls):
        if f.name == "holdings":
            values[f.name] = tuple(zip(raw.holding_ids, raw.holding_epochs))
        elif f.name == "delta":
            values[f.name] = bytes(raw.delta)
        else:
            values[f.name] = getattr(raw, f.name)
    return cls(**values)


def encode_status(s: GuideStatus) -> bytes:
    out = mrtm_lcm.guide_status_t()
    for f in dataclasses.fields(s):
        if f.name not in ("group", "topics"):
            setattr(out, f.name, getattr(s, f.name))
    out.group = [_member_to_lcm(m) for m in s.group]
    out.n_group = len(out.group)
    out.topics = list(s.topics)
    out.n_topics = len(out.topics)
    return out.encode()


def decode_status(data: bytes) -> GuideStatus:
    raw = _decode_struct(mrtm_lcm.guide_status_t, data)
    if not raw.robot:
        raise DecodeError("malformed", "guide status without a robot")
    return GuideStatus(raw.robot, raw.utime, raw.topic, raw.location, raw.next_location,
                       raw.floor, tuple(_member_from_lcm(m) for m in raw.group), raw.told,
                       tuple(raw.topics), raw.transfers_in)
