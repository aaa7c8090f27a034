"""A key for each pair of robots of a roster, from the Ed25519 keys they already have.

Each member's Ed25519 key is also an X25519 key (the birational map from the Edwards
curve to the Montgomery one, as libsodium's ``crypto_sign_ed25519_*_to_curve25519`` and
age's SSH keys do): two members agree on a secret with their own private key and the
other's public key from the roster, with no new key to issue or carry. The secret goes
through HKDF-SHA256 bound to the team and to both names. Only the two of them can compute
it, so a MAC with it proves one of the pair to the other; a member dropped from the
roster has no public key there, so no pair key, at once.
"""
from __future__ import annotations

import hashlib
from functools import cache
from types import SimpleNamespace

__all__ = ["x25519_public", "x25519_private", "pair_key", "PairKeyError"]

_P = 2 ** 255 - 19
INFO = b"mrtm pairwise mac v4"


class PairKeyError(ValueError):
    """No key can be agreed with this public key (not a point of the curve, or of low
    order)."""


@cache
def _x25519() -> SimpleNamespace:
    from cryptography.hazmat.primitives import hashes
    from cryptography.hazmat.primitives.asymmetric.x25519 import (X25519PrivateKey,
                                                                  X25519PublicKey)
    from cryptography.hazmat.primitives.kdf.hkdf import HKDF
    return SimpleNamespace(Private=X25519PrivateKey, Public=X25519PublicKey, HKDF=HKDF,
                           SHA256=hashes.SHA256)


def x25519_public(ed_public: bytes) -> bytes:
    """The Montgomery u of an Ed25519 public key (32 bytes): u = (1 + y) / (1 - y) mod p."""
    if len(ed_public) != 32:
        raise PairKeyError(f"an Ed25519 public key is 32 bytes, not {len(ed_public)}")
    y = int.from_bytes(ed_public, "little") & ((1 << 255) - 1)
    if y >= _P or y == 1:
        raise PairKeyError("not an Ed25519 public key of a usable point")
    u = (1 + y) * pow(1 - y, _P - 2, _P) % _P
    return u.to_bytes(32, "little")


def x25519_private(ed_seed: bytes) -> bytes:
    """The X25519 scalar of an Ed25519 private key's 32-byte seed (its SHA-512's first
    half, which X25519 clamps)."""
    if len(ed_seed) != 32:
        raise PairKeyError(f"an Ed25519 seed is 32 bytes, not {len(ed_seed)}")
    return hashlib.sha512(ed_seed).digest()[:32]


def pair_key(my_seed: bytes, their_public: bytes, team: str, me: str, them: str) -> bytes:
    """The 32-byte key ``me`` and ``them`` share in ``team`` (the same from either side)."""
    x = _x25519()
    try:
        secret = x.Private.from_private_bytes(x25519_private(my_seed)).exchange(
            x.Public.from_public_bytes(x25519_public(their_public)))
    except ValueError as exc:        # an all-zero secret: a low-order point
        raise PairKeyError(f"no key agreed with {them}: {exc}") from None
    names = "\n".join(sorted((me, them)))
    info = INFO + b"\n" + team.encode() + b"\n" + names.encode()
    return x.HKDF(algorithm=x.SHA256(), length=32, salt=None, info=info).derive(secret)
