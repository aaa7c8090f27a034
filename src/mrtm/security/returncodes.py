"""Return codes: what a visitor who may come back is given at the desk, and the pseudonym
it stands for on the team bus.

A code is ``LENGTH`` characters of ``ALPHABET`` (no 0/O, no 1/I: read aloud and typed
without doubt) and a check character (Luhn mod 32), shown as ``K7Q2M9-X``. A mistyped
character fails the check, and so do two neighbours swapped but for ``2`` and ``Z`` (the
alphabet's first and last: the one swap Luhn's method cannot see, as ``09`` in base 10): it
is told as wrong, never matched to another visitor. What a visitor types is read in any letter case, with or without the
dash and spaces (``parse``).

The pseudonym is derived from the code with the team key (HMAC-SHA256 under a key of its
own, HKDF from the team key): ``r-`` and 16 hex digits. The code never travels; without
the key the pseudonym says nothing of it. ``r-`` marks a visitor who chose to be
remembered: the guides keep what they heard (never who they are) for the return retention
(``mrtm.tour.history``).
"""
from __future__ import annotations

import hashlib
import hmac
import secrets

__all__ = ["ALPHABET", "LENGTH", "PREFIX", "ReturnCodes", "new_code", "parse", "show",
           "check_character", "is_returning"]

ALPHABET = "23456789ABCDEFGHJKLMNPQRSTUVWXYZ"
LENGTH = 6
#: A returning visitor's pseudonym starts so (a new visitor's: ``v-``).
PREFIX = "r-"
_N = len(ALPHABET)


def check_character(body: str) -> str:
    """The Luhn mod 32 check character of ``body`` (characters of ALPHABET)."""
    total, factor = 0, 2
    for ch in reversed(body):
        addend = factor * ALPHABET.index(ch)
        total += addend // _N + addend % _N
        factor = 3 - factor
    return ALPHABET[(_N - total % _N) % _N]


def new_code() -> str:
    """A fresh code: LENGTH random characters and their check character."""
    body = "".join(secrets.choice(ALPHABET) for _ in range(LENGTH))
    return body + check_character(body)


def parse(typed: str) -> str | None:
    """The code ``typed`` stands for (``k7q2 m9-x`` is ``K7Q2M9X``), or None when it is not
    one: the wrong length, a character outside the alphabet, or a failed check."""
    text = "".join(typed.split()).replace("-", "").upper()
    if len(text) != LENGTH + 1 or any(ch not in ALPHABET for ch in text):
        return None
    return text if check_character(text[:-1]) == text[-1] else None


def show(code: str) -> str:
    """The code as it is said and shown: ``K7Q2M9-X``."""
    return f"{code[:-1]}-{code[-1]}"


def is_returning(pseudonym: str) -> bool:
    """Whether a visitor's pseudonym is a returning visitor's (derived from a code)."""
    return pseudonym.startswith(PREFIX)


class ReturnCodes:
    """Pseudonyms from codes, with a key derived from the team key."""

    def __init__(self, team_key: bytes):
        from cryptography.hazmat.primitives import hashes
        from cryptography.hazmat.primitives.kdf.hkdf import HKDF
        self._key = HKDF(algorithm=hashes.SHA256(), length=32, salt=b"mrtm team bus",
                         info=b"mrtm/return-code/v1").derive(bytes(team_key))

    def pseudonym(self, code: str) -> str:
        """The returning visitor's id on the team bus for ``code`` (a parsed one)."""
        digest = hmac.new(self._key, code.encode("ascii"), hashlib.sha256).hexdigest()
        return PREFIX + digest[:16]
