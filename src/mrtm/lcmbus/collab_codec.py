"""The participant-exchange messages and guide status as LCM structs (``collab_t``,
``guide_status_t``). Channels: ``MRTM_COLLAB.<to>`` and ``MRTM_GUIDE_STATUS``."""
from __future__ import annotations

import dataclasses
import struct

import mrtm_lcm
from mrtm.collab import messages as msgs
from mrtm.lcmbus.codec import DecodeError

__all__ = ["encode", "decode", "channel", "GuideStatus", "encode_status", "decode_status",
           "COLLAB_PREFIX", "STATUS_CHANNEL"]

COLLAB_PREFIX = "MRTM_COLLAB."
STATUS_CHANNEL = "MRTM_GUIDE_STATUS"
KINDS = {cls.__name__: cls for cls in (msgs.Beat, msgs.ContextRequest, msgs.Context,
                                       msgs.Give, msgs.Accept, msgs.Refuse, msgs.Take,
                                       msgs.Commit, msgs.Ack)}
_MAX_DELTA = 1 << 20


@dataclasses.dataclass(frozen=True)
class GuideStatus:
    """What a guide announces while touring."""
    robot: str
    utime: int = 0
    topic: str = ""
    location: str = ""
    next_location: str = ""
    floor: int = 0
    group: tuple[str, ...] = ()
    told: int = 0


def channel(to: str) -> str:
    return COLLAB_PREFIX + to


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
    if len(data) < 8:
        raise DecodeError("truncated", f"message of {len(data)} bytes")
    if bytes(data[:8]) != mrtm_lcm.collab_t._get_packed_fingerprint():
        raise DecodeError("unknown_type", "not a collab_t message")
    try:
        raw = mrtm_lcm.collab_t.decode(data)
    except (ValueError, struct.error, UnicodeDecodeError, IndexError, MemoryError) as exc:
        raise DecodeError("malformed", f"malformed collab_t: {exc}") from None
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
        setattr(out, f.name, list(getattr(s, f.name)) if f.name == "group"
                else getattr(s, f.name))
    out.n_group = len(s.group)
    return out.encode()


def decode_status(data: bytes) -> GuideStatus:
    if len(data) < 8 or bytes(data[:8]) != mrtm_lcm.guide_status_t._get_packed_fingerprint():
        raise DecodeError("unknown_type", "not a guide_status_t message")
    try:
        raw = mrtm_lcm.guide_status_t.decode(data)
    except (ValueError, struct.error, UnicodeDecodeError, IndexError, MemoryError) as exc:
        raise DecodeError("malformed", f"malformed guide_status_t: {exc}") from None
    if not raw.robot:
        raise DecodeError("malformed", "guide status without a robot")
    return GuideStatus(raw.robot, raw.utime, raw.topic, raw.location, raw.next_location,
                       raw.floor, tuple(raw.group), raw.told)
