"""What a message verified under the team roster may say for its signer: each kind's rule
is its decoder's (``mrtm.wire.decoders``, ``Decoder.admit``): a message that speaks for
another robot than its signer is dropped (``sender_mismatch``), one that offers, answers
or asks what the roster does not grant its signer too (``not_granted``)."""
from __future__ import annotations

from mrtm.security.identity import RosterHolder
from mrtm.teambus import channels
from mrtm.wire.codec import DecodeError, peek_header
from mrtm.wire.decoders import decoder_for

__all__ = ["Admission"]


class Admission:
    """``admission(channel, sender, payload)``: a drop reason, or None (the signed
    transport's ``admit``)."""

    def __init__(self, holder: RosterHolder):
        self.holder = holder

    def __call__(self, channel: str, sender: str, payload: bytes) -> str | None:
        if channel == channels.ROSTER:
            return None               # judged by the authority's signature, not the sender
        decoder = decoder_for(channel)
        if decoder is None:
            return None               # no message travels there: the receiver drops it
        try:
            value = decoder.decode(payload, channel)
        except DecodeError as exc:
            # a request that does not decode is refused to the caller its header names
            # (mrtm.bridge.rpc): only to its signer, or a member could fail another's call
            header = exc.header or (peek_header(payload) if decoder.name == "call" else None)
            caller = getattr(header, "caller", sender)
            return "sender_mismatch" if caller != sender else None
        kind, value = value if decoder.name == "call" else (decoder.name, value)
        return decoder.admit(kind, value, channel, sender, self.holder.entry(sender))
