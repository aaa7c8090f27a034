"""Opening the team bus a config names: the transport by its URL's scheme, signed with the
team key when the config names a key file, or by this robot itself (its identity, under the
team roster) when it names an identity and a roster.

=================  ==========  ==========================
URL                transport   module
=================  ==========  ==========================
``udpm://...``     LCM         ``mrtm.lcmbus.transport``
``memq://``        LCM         ``mrtm.lcmbus.transport``
``zenoh:?...``     Zenoh       ``mrtm.zenohbus.transport``
=================  ==========  ==========================

A transport module offers ``check_url(url)`` (ConfigError naming the problem) and
``open_transport(url)``; it is imported only when a URL of its scheme is used. A new
transport is one module and one line here.
"""
from __future__ import annotations

import importlib

from mrtm.core.errors import ConfigError
from mrtm.teambus.keys import load_key
from mrtm.teambus.privacy import Sealer
from mrtm.teambus.signing import SignedTransport

__all__ = ["TRANSPORTS", "check_url", "open_transport", "open_team_bus", "open_config_bus",
           "scheme", "sealer_of"]

TRANSPORTS = {
    "udpm": "mrtm.lcmbus.transport",
    "memq": "mrtm.lcmbus.transport",
    "file": "mrtm.lcmbus.transport",
    "zenoh": "mrtm.zenohbus.transport",
}


def scheme(url: str) -> str:
    """The scheme of a team-bus URL; ConfigError when no transport has it."""
    name = url.split(":", 1)[0] if isinstance(url, str) and ":" in url else ""
    if name not in TRANSPORTS:
        raise ConfigError(f"{url!r} is not a team-bus URL (udpm://GROUP:PORT?ttl=N for LCM, "
                          "zenoh:?listen=...&connect=... for Zenoh)")
    return name


def _module(url: str):
    return importlib.import_module(TRANSPORTS[scheme(url)])


def check_url(url: str) -> None:
    """ConfigError naming what is wrong with ``url``."""
    _module(url).check_url(url)


def open_transport(url: str):
    """The bare transport of ``url`` (unsigned: what a recorder or a relay carries)."""
    return _module(url).open_transport(url)


def open_team_bus(url: str, sender: str, key_file: str | None = None, *,
                  identity_file: str | None = None, roster_file: str | None = None):
    """The team-bus transport of ``sender``. With ``roster_file`` every message is signed by
    this robot (``identity_file``; without one it only listens) and checked against the
    roster, which a newer one heard on the bus replaces; else signed with the team key
    when ``key_file`` is given; else unsigned. KeyFileError / ConfigError name an unusable
    file; BusError a bus that cannot be opened."""
    key = load_key(key_file) if key_file else None
    sealer = Sealer(key) if key is not None else None
    if roster_file:
        from mrtm.teambus import identity as ident
        holder = ident.RosterHolder(ident.load_roster(roster_file))
        me = ident.load_identity(identity_file) if identity_file else None
        if me is not None and holder.entry(me.name) is None:
            raise ConfigError(f"{identity_file}: {me.name} is not in the roster {roster_file}")
        team = SignedTransport(open_transport(url), ident.RobotScheme(holder, me), sender,
                               admit=ident.Admission(holder))
        team.roster, team.sealer = holder, sealer

        def on_roster(channel, data):
            if holder.offer(data) and me is not None and holder.entry(me.name) is not None:
                team.publish(channel, data)        # once, for those who did not hear it
        team.subscribe(ident.ROSTER_CHANNEL, on_roster)
        return team
    inner = open_transport(url)
    if key is None:
        return inner
    team = SignedTransport(inner, key, sender)
    team.sealer = sealer
    return team


def sealer_of(transport):
    """The sealer of personal fields a team-bus transport was opened with (None: the
    team bus has no key, and they travel in clear)."""
    return getattr(transport, "sealer", None)


def open_config_bus(config, sender: str | None = None):
    """The team bus as a bridge config names it (URL, key, identity, roster), for
    ``sender`` (default: the config's robot)."""
    return open_team_bus(config.team_bus, sender or config.robot, config.team_key_file,
                         identity_file=config.identity_file, roster_file=config.roster_file)
