"""Opening the team bus a config names, as one value: the transport (by its URL's scheme,
``mrtm.teambus.transports``), signed with the team key when the config names a key file, or
by this robot itself (its identity, under the team roster) when it names an identity and a
roster; the sealer of visitors' data (from the team key); the roster in force.
"""
from __future__ import annotations

from dataclasses import dataclass

from mrtm.core.errors import ConfigError
from mrtm.security.identity import (READERS, RobotScheme, RosterHolder, load_identity,
                                   load_roster)
from mrtm.security.keys import load_key
from mrtm.security.privacy import Sealer
from mrtm.security.signing import SignedTransport
from mrtm.teambus import channels, transports
from mrtm.wire.admission import Admission

__all__ = ["TeamBus", "open_team_bus", "open_config_bus", "config_sealer"]


@dataclass(frozen=True)
class TeamBus:
    """An open team bus: ``transport`` (the one to publish and subscribe on), ``sender``
    (the id its envelopes carry), ``sealer`` (None: no team key, visitors' data travels in
    clear) and ``roster`` (the roster in force, None without one)."""
    transport: object
    sender: str
    sealer: Sealer | None = None
    roster: RosterHolder | None = None
    bare: object = None

    def close(self) -> None:
        self.transport.close()

    def unreached(self) -> list[str]:
        """The endpoints listed to connect to that the bare transport has no link to now
        (Zenoh; an LCM bus has none to list)."""
        missing = getattr(self.bare or self.transport, "missing", None)
        return missing() if missing is not None else []


def open_team_bus(url: str, sender: str, key_file: str | None = None, *,
                  identity_file: str | None = None, roster_file: str | None = None,
                  previous_key_files=()) -> TeamBus:
    """The team bus of ``sender``. With ``roster_file`` every message is signed by this
    robot (``identity_file``; without one it only listens) and checked against the roster,
    which a newer one heard on the bus replaces; else signed with the team key when
    ``key_file`` is given; else unsigned. Visitors' data is sealed with the team key (what
    ``previous_key_files``, the keys before a rotation, sealed is still opened); under a
    roster only a reader kind holds it. KeyFileError / ConfigError name an unusable file;
    BusError a bus that cannot be opened."""
    key = load_key(key_file) if key_file else None
    sealer = _sealer(key, previous_key_files)
    if roster_file:
        holder = RosterHolder(load_roster(roster_file))
        me = load_identity(identity_file) if identity_file else None
        if me is not None and holder.entry(me.name) is None:
            raise ConfigError(f"{identity_file}: {me.name} is not in the roster {roster_file}")
        kind = holder.entry(me.name).kind if me is not None else None
        if key is not None and kind is not None and kind not in READERS:
            raise ConfigError(f"{me.name} is a roster {kind}: it reads no visitor's data, "
                              f"so it holds no team key (drop {key_file} from its config)")
        bare = transports.open_transport(url)
        team = SignedTransport(bare, RobotScheme(holder, me), sender, admit=Admission(holder))

        def on_roster(channel, data):
            if holder.offer(data) and me is not None and holder.entry(me.name) is not None:
                team.publish(channel, data)        # once, for those who did not hear it
        team.subscribe(channels.exactly(channels.ROSTER), on_roster)
        return TeamBus(team, team.sender, sealer, holder, bare)
    bare = transports.open_transport(url)
    if key is None:
        return TeamBus(bare, sender, bare=bare)
    return TeamBus(SignedTransport(bare, key, sender), sender, sealer, bare=bare)


def open_config_bus(config, sender: str | None = None) -> TeamBus:
    """The team bus as a bridge config names it (URL, key, identity, roster), for
    ``sender`` (default: the config's robot)."""
    return open_team_bus(config.team_bus, sender or config.robot, config.team_key_file,
                         identity_file=config.identity_file, roster_file=config.roster_file,
                         previous_key_files=config.previous_team_key_files)


def _sealer(key: bytes | None, previous_key_files) -> Sealer | None:
    return Sealer(key, [load_key(p) for p in previous_key_files]) if key is not None else None


def config_sealer(config) -> Sealer | None:
    """What opens the visitors' data a bridge config's robot is sent (its team key, and the
    keys before a rotation), for a behaviour beside its MRTM (the speech that speaks a
    sealed sentence); None without a team key. KeyFileError names an unusable file."""
    key = load_key(config.team_key_file) if config.team_key_file else None
    return _sealer(key, config.previous_team_key_files)
