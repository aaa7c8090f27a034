"""Every robot speaking only as itself: per-robot Ed25519 keys under a team roster.

* An **identity file** (``mrtm-keygen robot NAME FILE``, mode 0600) holds one robot's name
  and Ed25519 private key; a robot's processes (MRTM, tour guide) share it.
* The **team roster** (JSON, ``mrtm-keygen roster ...``) lists each member's public key, its
  kind and the interfaces it may provide, with a version, signed by the **team authority**
  (an Ed25519 key kept off the robots; the roster names its public key, which each robot
  pins from the roster it starts with). A newer roster signed by that authority, heard on
  ``MRTM_ROSTER``, replaces the old one: a robot left out of it (revoked) is dropped.
* ``RobotScheme``: version-3 envelopes signed with the identity, verified against the
  roster. What a verified message may say for its signer is the wire's to judge
  (``mrtm.wire.admission``), each kind of message by its decoder's rule.
"""
from __future__ import annotations

import hashlib
import hmac
import json
import logging
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from functools import cache
from types import SimpleNamespace
from typing import TYPE_CHECKING

from mrtm.core.ids import ID
from mrtm.core.errors import ConfigError
from mrtm.security.keys import KeyFileError, generate_key, load_key, write_secret
from mrtm.security.pairwise import PairKeyError, pair_key
from mrtm.security.signing import MAC_LEN, SIG_LEN, EnvelopeError

if TYPE_CHECKING:
    from cryptography.hazmat.primitives.asymmetric.ed25519 import (Ed25519PrivateKey,
                                                                   Ed25519PublicKey)

__all__ = ["Identity", "RosterEntry", "Roster", "RosterHolder", "RobotScheme",
           "load_identity", "write_identity", "load_roster", "KINDS", "COMMANDERS", "READERS",
           "public_hex", "make_team", "signature_ok"]

log = logging.getLogger(__name__)

#: Pair keys a robot keeps (one per peer it talks to; past this, it starts again).
MAX_PAIRS = 4096

KINDS = ("companion", "receptionist", "agent", "operator")
#: The kinds whose members may command a guide (MRTM_GUIDE_CMD).
COMMANDERS = ("operator", "receptionist")
#: The kinds whose members read visitors' data (hold the team key that seals it, under a
#: roster); an agent (the directory) never does.
READERS = ("companion", "receptionist", "operator")


@cache
def _ed25519() -> SimpleNamespace:
    """``cryptography``'s Ed25519, imported when a roster or an identity is first used: a
    team on the shared key never loads it (8 MB in every MRTM)."""
    from cryptography.exceptions import InvalidSignature
    from cryptography.hazmat.primitives.asymmetric.ed25519 import (Ed25519PrivateKey,
                                                                   Ed25519PublicKey)
    from cryptography.hazmat.primitives.serialization import (Encoding, NoEncryption,
                                                              PrivateFormat, PublicFormat)
    return SimpleNamespace(InvalidSignature=InvalidSignature, Private=Ed25519PrivateKey,
                           Public=Ed25519PublicKey, Encoding=Encoding,
                           NoEncryption=NoEncryption, PrivateFormat=PrivateFormat,
                           PublicFormat=PublicFormat)


def signature_ok(key: Ed25519PublicKey, signature: bytes, data: bytes) -> bool:
    """Whether ``signature`` is ``key``'s of ``data``."""
    try:
        key.verify(signature, data)
        return True
    except (_ed25519().InvalidSignature, ValueError):
        return False


def public_raw(key: Ed25519PublicKey) -> bytes:
    ed = _ed25519()
    return key.public_bytes(ed.Encoding.Raw, ed.PublicFormat.Raw)


def public_hex(key: Ed25519PublicKey) -> str:
    return public_raw(key).hex()


def _public(hex_text: str, where: str) -> Ed25519PublicKey:
    try:
        raw = bytes.fromhex(hex_text)
        if len(raw) != 32:
            raise ValueError
        return _ed25519().Public.from_public_bytes(raw)
    except (ValueError, TypeError):
        raise ConfigError(f"{where}: not an Ed25519 public key (64 hex digits)") from None


@dataclass(frozen=True)
class Identity:
    """A robot's name and its private key."""
    name: str
    key: Ed25519PrivateKey

    @property
    def public(self) -> str:
        return public_hex(self.key.public_key())

    def seed(self) -> bytes:
        """The private key's 32 bytes (for the pair keys, ``mrtm.security.pairwise``)."""
        ed = _ed25519()
        return self.key.private_bytes(ed.Encoding.Raw, ed.PrivateFormat.Raw,
                                      ed.NoEncryption())


def write_identity(path, name: str, overwrite: bool = False) -> Identity:
    """A new identity for ``name`` in ``path`` (mode 0600): ``name`` on the first line,
    the private key's 32 bytes in hex on the second."""
    if not ID.fullmatch(name):
        raise ConfigError(f"robot name {name!r}: letters, digits, '_' and '-' only")
    ed = _ed25519()
    key = ed.Private.generate()
    raw = key.private_bytes(ed.Encoding.Raw, ed.PrivateFormat.Raw, ed.NoEncryption())
    write_secret(path, f"{name}\n{raw.hex()}\n".encode("ascii"), overwrite)
    return Identity(name, key)


def load_identity(path) -> Identity:
    """The identity in ``path``; KeyFileError names an unusable file."""
    raw = load_key(path, what="identity file", parse=False)
    try:
        name, hexkey = raw.decode("ascii").split()
        key = _ed25519().Private.from_private_bytes(bytes.fromhex(hexkey))
    except (ValueError, UnicodeDecodeError):
        raise KeyFileError(f"identity file {path}: not NAME and a hex Ed25519 key "
                           "(make one with: mrtm-keygen robot NAME FILE)") from None
    if not ID.fullmatch(name):
        raise KeyFileError(f"identity file {path}: {name!r} is not a robot name")
    return Identity(name, key)


@dataclass(frozen=True)
class RosterEntry:
    name: str
    kind: str
    key: Ed25519PublicKey = field(compare=False)
    interfaces: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Roster:
    """A signed list of the team's members; ``body`` is what the authority signed."""
    team: str
    version: int
    authority: Ed25519PublicKey = field(compare=False)
    entries: Mapping[str, RosterEntry] = field(compare=False)
    body: bytes = field(compare=False, repr=False)
    signature: bytes = field(compare=False, repr=False)

    def entry(self, name: str) -> RosterEntry | None:
        return self.entries.get(name)

    def verify(self, authority: Ed25519PublicKey) -> None:
        """ConfigError unless ``authority`` signed this roster."""
        try:
            authority.verify(self.signature, self.body)
        except _ed25519().InvalidSignature:
            raise ConfigError(f"roster of {self.team} v{self.version}: the signature is not "
                              "the team authority's") from None

    def to_json(self) -> bytes:
        return json.dumps({"roster": json.loads(self.body),
                           "signature": self.signature.hex()}, indent=2).encode() + b"\n"

    @classmethod
    def from_json(cls, data: bytes, where: str = "roster") -> "Roster":
        try:
            doc = json.loads(data)
            body_obj, signature = doc["roster"], bytes.fromhex(doc["signature"])
            team, version = body_obj["team"], body_obj["version"]
            members = body_obj["members"]
        except (ValueError, KeyError, TypeError, AttributeError):
            raise ConfigError(f"{where}: not a team roster (mrtm-keygen roster)") from None
        if not isinstance(version, int) or not isinstance(members, dict):
            raise ConfigError(f"{where}: version must be a number, members a mapping")
        entries = {}
        for name, m in members.items():
            if not ID.fullmatch(str(name)) or not isinstance(m, dict) or \
                    m.get("kind") not in KINDS:
                raise ConfigError(f"{where}: member {str(name)[:64]!r}: a robot name with a "
                                  f"kind of {', '.join(KINDS)}")
            entries[name] = RosterEntry(name, m["kind"], _public(m.get("key", ""),
                                                                 f"{where}: {name}"),
                                        frozenset(m.get("interfaces", ())))
        return cls(team, version, _public(body_obj.get("authority", ""), f"{where}: authority"),
                   entries, canonical(body_obj), signature)

    @classmethod
    def make(cls, team: str, version: int, authority: Ed25519PrivateKey,
             members: Mapping[str, dict]) -> "Roster":
        """A roster signed by ``authority``; ``members``: name -> {kind, key (hex),
        interfaces}."""
        body = {"team": team, "version": version,
                "authority": public_hex(authority.public_key()),
                "members": {n: {"kind": m["kind"], "key": m["key"],
                                "interfaces": sorted(m.get("interfaces", ()))}
                            for n, m in sorted(members.items())}}
        raw = canonical(body)
        return cls.from_json(json.dumps({"roster": body,
                                         "signature": authority.sign(raw).hex()}).encode())

    def members(self) -> dict[str, dict]:
        return json.loads(self.body)["members"]


def canonical(obj) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()


def load_roster(path) -> Roster:
    """The roster in ``path``, checked against the authority it names."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ConfigError(f"roster {path}: cannot read: {exc.strerror}") from None
    roster = Roster.from_json(data, str(path))
    roster.verify(roster.authority)
    return roster


class RosterHolder:
    """The roster in force: the one a robot started with, then any newer one signed by the
    authority that roster names (pinned). ``offer(data)`` takes a roster heard on the bus."""

    def __init__(self, roster: Roster):
        self._roster = roster
        self.authority = roster.authority
        self._lock = threading.Lock()

    @property
    def roster(self) -> Roster:
        with self._lock:
            return self._roster

    def entry(self, name: str) -> RosterEntry | None:
        return self.roster.entry(name)

    def offer(self, data: bytes) -> bool:
        """Adopt a newer roster (True); older, same, foreign or forged ones change nothing."""
        try:
            new = Roster.from_json(data)
            new.verify(self.authority)
        except ConfigError as exc:
            log.warning("a roster heard on the team bus was refused: %s", exc)
            return False
        with self._lock:
            if new.team != self._roster.team or new.version <= self._roster.version:
                return False
            gone = sorted(set(self._roster.entries) - set(new.entries))
            self._roster = new
        log.info("team roster v%d in force%s", new.version,
                 f"; revoked: {', '.join(gone)}" if gone else "")
        return True


class RobotScheme:
    """Envelope tags of a robot speaking as itself (``identity``; None: this process only
    listens), under the roster. Version 3: signed with the identity, checked by anyone with
    the public key the roster lists for the sender. Version 4, a call's request, ack and
    reply (addressed to one robot, ``mrtm.teambus.channels.addressee``): an HMAC-SHA256
    with the key the sender and the addressee share (``mrtm.security.pairwise``), checked
    by the addressee alone; ``pairwise=False`` signs those too."""
    version = 3
    tag_len = SIG_LEN
    tag_lens = {3: SIG_LEN, 4: MAC_LEN}

    def __init__(self, holder: RosterHolder, identity: Identity | None,
                 pairwise: bool = True):
        self.holder = holder
        self.identity = identity
        self.pairwise = pairwise and identity is not None
        self._pairs: dict[tuple[str, bytes], hmac.HMAC] = {}   # (peer, its key) -> MAC
        self._seed = identity.seed() if self.pairwise else b""

    def version_for(self, sender: str, to: str | None) -> int:
        return 4 if self.pairwise and to is not None and self.holder.entry(to) is not None \
            else 3

    def _mac(self, peer: str) -> hmac.HMAC:
        """The keyed MAC this robot shares with ``peer`` as the roster lists it now."""
        entry = self.holder.entry(peer)
        if entry is None:
            raise EnvelopeError("unknown_sender", f"{peer} is not in the team roster")
        key = (peer, public_raw(entry.key))
        mac = self._pairs.get(key)
        if mac is None:
            try:
                secret = pair_key(self._seed, key[1], self.holder.roster.team,
                                  self.identity.name, peer)
            except PairKeyError as exc:
                raise EnvelopeError("bad_signature", str(exc)) from None
            if len(self._pairs) >= MAX_PAIRS:
                self._pairs.clear()
            mac = self._pairs[key] = hmac.new(secret, digestmod=hashlib.sha256)
        return mac.copy()

    def tag(self, sender: str, message: bytes, version: int = 3, to: str | None = None
            ) -> bytes:
        if self.identity is None or sender != self.identity.name:
            raise EnvelopeError("unknown_sender", f"this process has no identity to sign as "
                                f"{sender!r} (identity_file)")
        if version == 4:
            mac = self._mac(to)
            mac.update(message)
            return mac.digest()
        return self.identity.key.sign(message)

    def check(self, sender: str, message: bytes, tag: bytes, version: int = 3,
              to: str | None = None) -> None:
        if version == 4:
            if not self.pairwise or to != self.identity.name:
                raise EnvelopeError("not_addressed", f"a pairwise tag between {sender} and "
                                    f"{to}: only {to} can check it")
            mac = self._mac(sender)
            mac.update(message)
            if not hmac.compare_digest(mac.digest(), tag):
                raise EnvelopeError("bad_signature", f"not the key {sender} shares with "
                                    f"{to}")
            return
        entry = self.holder.entry(sender)
        if entry is None:
            raise EnvelopeError("unknown_sender", f"{sender} is not in the team roster")
        try:
            entry.key.verify(tag, message)
        except _ed25519().InvalidSignature:
            raise EnvelopeError("bad_signature", f"not {sender}'s signature") from None


def make_team(folder, members: dict[str, tuple[str, tuple[str, ...]]], team: str = "team",
              overwrite: bool = False) -> Path:
    """Every secret of a team in ``folder``: ``members`` maps names to (kind, interfaces).
    The roster's path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    generate_key(folder / "team.key", overwrite=overwrite)
    authority = write_identity(folder / "authority.key", "authority", overwrite)
    entries = {}
    for name, (kind, interfaces) in members.items():
        ident = write_identity(folder / f"{name}.id", name, overwrite)
        entries[name] = {"kind": kind, "key": ident.public, "interfaces": list(interfaces)}
    roster = Roster.make(team, 1, authority.key, entries)
    (folder / "roster.json").write_bytes(roster.to_json())
    return folder / "roster.json"
