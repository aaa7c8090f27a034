"""Reading a recorded team bus (an LCM event log: ``lcm-logger``, ``mrtm-team record``):
each message with its envelope opened and its payload decoded by its channel. The demo's
summary and the bandwidth benchmark read logs through it."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from mrtm.security.identity import RobotScheme, RosterHolder, load_roster
from mrtm.security.signing import EnvelopeCodec, EnvelopeError
from mrtm.wire.decoders import decode_message

__all__ = ["LoggedMessage", "read_team_log", "log_opener"]

#: The channel LCM's tools publish their own self test on.
LCM_SELF_TEST = "LCM_SELF_TEST"


@dataclass(frozen=True)
class LoggedMessage:
    """One message of a log: its channel, when it was logged (microseconds), its size on the
    wire, and its payload and decoded ``(kind, value)`` (``kind`` None: it did not open or
    decode)."""
    channel: str
    utime: int
    size: int
    payload: bytes
    kind: str | None
    value: object


def log_opener(roster_file) -> EnvelopeCodec:
    """An opener of a recorded team bus's envelopes under a roster: checks each robot's
    signature (a call's pairwise tag it cannot: ``read_team_log`` reads those unchecked),
    signs nothing."""
    return EnvelopeCodec(RobotScheme(RosterHolder(load_roster(roster_file)), None))


def _open(opener: EnvelopeCodec, event) -> bytes:
    """The payload of a logged envelope; a call's pairwise tag (only its two robots can
    check it) is read unchecked, as the log's reader is neither of them."""
    try:
        return opener.open(event.channel, event.data).payload
    except EnvelopeError as exc:
        if exc.reason != "not_addressed":
            raise
        return opener.open(event.channel, event.data, check=False).payload


def read_team_log(path, opener: EnvelopeCodec | None) -> Iterator[LoggedMessage]:
    """Every message of the log at ``path``, in order (``opener``: the envelopes' opener;
    None for an unsigned team bus)."""
    import lcm
    for event in lcm.EventLog(str(path), "r"):
        if event.channel == LCM_SELF_TEST:
            continue
        payload, kind, value = b"", None, None
        try:
            payload = event.data if opener is None else _open(opener, event)
            kind, value = decode_message(event.channel, payload)
        except ValueError:
            pass
        yield LoggedMessage(event.channel, event.timestamp, len(event.data), payload, kind,
                            value)
