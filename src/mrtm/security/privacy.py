"""Visitors' personal data on the team bus, encrypted: ChaCha20-Poly1305 (``cryptography``)
with a key per purpose, derived from the team key by HKDF-SHA256.

What is sealed: a participant's profile (name, age, origin, city, interests) wherever it
travels (guide status, operator commands, the catalogue's ``sealed`` arguments such as
TourGuide.registerVisitor's, as text: ``seal_text``), every knowledge delta of the exchange
(profiles, what each visitor knows and heard), who heard each item told and visitors'
pictures (``MRTM_GUIDE_RECORD``). What stays readable: routing (channels,
robot ids, request ids), a participant's pseudonymous id, epochs, coverage figures. A
sealed field is bound to where it travels (the additional data names the robot and the
participant or the exchange), so it cannot be moved into another message.

Layout of a sealed field: 12-byte random nonce, then ciphertext and 16-byte tag. Without a
team key the fields travel as they are (a trusted lab network only). ``cryptography`` is
loaded at the first seal or open: a process that never handles personal data (a CoBot's
MRTM) does not pay its memory.
"""
from __future__ import annotations

import base64
import binascii
import os
import secrets
import threading

__all__ = ["Sealer", "PURPOSES", "NONCE_LEN", "Unsealable", "pseudonym", "SEALED_PREFIX",
           "is_sealed", "seal_text", "open_text"]

PURPOSES = ("profile", "delta")
NONCE_LEN = 12
#: How a sealed text starts (then the base64 of nonce, ciphertext and tag).
SEALED_PREFIX = "sealed:"


def pseudonym() -> str:
    """A new visitor's id on the team bus: ``v-`` and 16 random hex digits (64 bits: two
    visitors of a building's lifetime never share one, which would merge them), never a
    name."""
    return f"v-{secrets.token_hex(8)}"


class Unsealable(ValueError):
    """A sealed field that does not open with this team's key (altered, moved, or another
    team's)."""


class Sealer:
    """Seals and opens personal fields with keys derived from ``team_key``; what was sealed
    with one of the ``previous`` team keys (before a rotation) it still opens, never seals
    with."""

    def __init__(self, team_key: bytes, previous=()):
        self._team_key = bytes(team_key)
        self._aead: dict | None = None
        self._lock = threading.Lock()
        self._previous = [Sealer(k) for k in previous]

    def _cipher(self, purpose: str):
        with self._lock:
            if self._aead is None:
                from cryptography.hazmat.primitives import hashes
                from cryptography.hazmat.primitives.ciphers.aead import ChaCha20Poly1305
                from cryptography.hazmat.primitives.kdf.hkdf import HKDF
                self._aead = {p: ChaCha20Poly1305(HKDF(
                    algorithm=hashes.SHA256(), length=32, salt=b"mrtm team bus",
                    info=f"mrtm/{p}/v1".encode()).derive(self._team_key)) for p in PURPOSES}
            return self._aead[purpose]

    def seal(self, purpose: str, plaintext: bytes, aad: bytes) -> bytes:
        nonce = os.urandom(NONCE_LEN)
        return nonce + self._cipher(purpose).encrypt(nonce, plaintext, aad)

    def open(self, purpose: str, sealed: bytes, aad: bytes) -> bytes:
        from cryptography.exceptions import InvalidTag
        if len(sealed) < NONCE_LEN + 16:
            raise Unsealable(f"a sealed {purpose} of {len(sealed)} bytes")
        try:
            return self._cipher(purpose).decrypt(sealed[:NONCE_LEN], sealed[NONCE_LEN:], aad)
        except InvalidTag:
            for old in self._previous:
                try:
                    return old.open(purpose, sealed, aad)
                except Unsealable:
                    pass
            raise Unsealable(f"a sealed {purpose} that does not open with this team's "
                             "key") from None


def is_sealed(text: str) -> bool:
    return isinstance(text, str) and text.startswith(SEALED_PREFIX)


def seal_text(sealer: Sealer, text: str, aad: bytes) -> str:
    """``text`` sealed as text (``SEALED_PREFIX`` and base64), for a string field."""
    raw = sealer.seal("profile", text.encode("utf-8", "surrogatepass"), aad)
    return SEALED_PREFIX + base64.b64encode(raw).decode("ascii")


def open_text(sealer: Sealer, text: str, aad: bytes) -> str:
    """The text ``seal_text`` sealed; Unsealable when it does not open here."""
    try:
        raw = base64.b64decode(text[len(SEALED_PREFIX):], validate=True)
    except (binascii.Error, ValueError):
        raise Unsealable("a sealed text that is not base64") from None
    try:
        return sealer.open("profile", raw, aad).decode("utf-8")
    except UnicodeDecodeError:
        raise Unsealable("a sealed text that is not UTF-8") from None
