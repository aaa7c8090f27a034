"""Open the team bus as a robot's config says: LCM, signed with the team key when the
config names a key file."""
from __future__ import annotations

from mrtm.bus.keys import load_key
from mrtm.bus.signing import SignedTransport
from mrtm.lcmbus.transport import LcmTransport

__all__ = ["open_team_bus"]


def open_team_bus(url: str, sender: str, key_file: str | None = None):
    """The team-bus transport of ``sender``: signed when ``key_file`` is given.
    KeyFileError (a ValueError) names an unusable key file."""
    key = load_key(key_file) if key_file else None
    inner = LcmTransport(url)
    if key is None:
        return inner
    return SignedTransport(inner, key, sender)
