"""Announces built as the bridge builds its own (``mrtm.bridge.mrtm``): the wire
fingerprints of the provided methods and the catalogue's fingerprint."""
from __future__ import annotations

from mrtm import catalogue
from mrtm.core.registry import Announce, Position, Registry
from mrtm.wire import codec


def announce(robot: str, kind: str, provides, available: bool = True,
             position: Position = Position(), seq: int = 1, lease_s: float = 3.0,
             languages=("en",)) -> Announce:
    provides = frozenset(provides)
    return Announce(robot, kind, provides, available, position, seq, lease_s,
                    codec.wire_fingerprints(provides), catalogue.catalogue_fingerprint(),
                    languages=tuple(languages))


def registry() -> Registry:
    """A registry comparing announces with this build, as the bridge's does."""
    return Registry(codec.wire_fingerprints())
