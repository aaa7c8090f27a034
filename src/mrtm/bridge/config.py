"""Bridge config YAML: read once at start-up into frozen values, validated.

Every error names the file and the key. Example (config/cobot1.yaml)::

    robot: cobot1
    kind: companion                 # companion | receptionist | agent
    team_bus: udpm://239.255.76.67:7667?ttl=1   # LCM; or zenoh:?listen=...&connect=...
    team_key_file: ../build/team.key  # HMAC key of the team bus (relative to this file),
                                    # which seals visitors' data; under a roster only a
                                    # reader holds it (an agent gives none)
    identity_file: ../build/team/cobot1.id  # optional, with roster_file: this robot signs as
    roster_file: ../build/team/roster.json  #   itself, under the team roster
    previous_team_key_files: [old.key]  # optional: keys before a rotation, opened with
    lease_s: 6.0                    # optional
    announce_period_s: 2.0          # optional
    ack_timeout_s: 0.5              # optional
    deadlines: {Speech.say: 15}     # optional, seconds, per catalogue method
    languages: [en, es]             # optional: what its guide speaks to visitors
                                    # (mrtm.core.languages; default [en])
    bids: {rule: coverage}          # optional: how the best quote is chosen
                                    # (mrtm.core.bids: coverage | wait | score)
    providers:                      # interfaces this robot performs itself
      Navigation: {ros: behaviours} # ROS services behaviours/Navigation/<method>
      Speech: {lcm: speech}         # LCM target "speech" on local_bus
      Directory: {builtin: directory, table: directory.yaml}
    local_bus: udpm://...           # Tank: the robot's own LCM bus
"""
from __future__ import annotations

import types
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import yaml

from mrtm import catalogue
from mrtm.core.bids import BidRule, parse_rule
from mrtm.core.ids import ID
from mrtm.teambus import channels
from mrtm.core.errors import ConfigError
from mrtm.core.languages import DEFAULT, SPOKEN
from mrtm.teambus.transports import check_url, scheme
from mrtm.paths import config_path

__all__ = ["ConfigError", "ProviderConfig", "BridgeConfig", "load_config", "parse_config",
           "derived_config"]

KINDS = ("companion", "receptionist", "agent")
PROVIDER_KINDS = ("ros", "lcm", "builtin")
BUILTINS = ("directory",)


@dataclass(frozen=True)
class ProviderConfig:
    """How this robot reaches its own provider of ``interface``."""
    interface: str
    via: str                 # ros | lcm | builtin
    address: str             # ROS service prefix, LCM target, or builtin name
    options: Mapping[str, object] = field(default_factory=dict, hash=False)


@dataclass(frozen=True)
class BridgeConfig:
    robot: str
    kind: str
    team_bus: str
    providers: Mapping[str, ProviderConfig]
    lease_s: float = 6.0
    announce_period_s: float = 2.0
    ack_timeout_s: float = 0.5
    deadlines: Mapping[str, float] = field(default_factory=dict, hash=False)
    local_bus: str | None = None
    local_prefix: str = channels.LOCAL_PREFIX
    team_key_file: str | None = None
    identity_file: str | None = None
    roster_file: str | None = None
    #: team keys before a rotation: what they sealed is still opened, never sealed with
    previous_team_key_files: tuple[str, ...] = ()
    #: the languages this robot speaks to visitors, announced (a booking asks for one)
    languages: tuple[str, ...] = DEFAULT
    #: how this robot's callers' quotes are ranked (TourGuide.quote, mrtm.core.bids)
    bids: BidRule = BidRule()
    source: str = "<config>"

    def deadline(self, m: catalogue.Method) -> float:
        """Seconds a call of ``m`` may take, end to end."""
        return self.deadlines.get(m.qualname, m.deadline_s)


_KEYS = {"robot", "kind", "team_bus", "providers", "lease_s", "announce_period_s",
         "previous_team_key_files",
         "ack_timeout_s", "deadlines", "local_bus", "local_prefix", "team_key_file",
         "identity_file", "roster_file", "languages", "bids"}


def load_config(path) -> BridgeConfig:
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    return parse_config(data, str(path))


def _beside(url: str, source: str) -> str:
    """``url`` with a relative ``tls=`` folder made relative to the config file ``source``."""
    head, _, query = url.partition("?")
    parts = []
    for part in query.split("&"):
        name, eq, value = part.partition("=")
        if name == "tls" and value and not Path(value).is_absolute():
            value = str(Path(source).parent / value)
        parts.append(f"{name}{eq}{value}")
    return f"{head}?{'&'.join(parts)}"


def parse_config(data, source: str = "<config>") -> BridgeConfig:
    def fail(key, problem):
        raise ConfigError(f"{source}: key '{key}': {problem}")

    if not isinstance(data, dict):
        raise ConfigError(f"{source}: must be a mapping of keys to values")
    for key in data:
        if key not in _KEYS:
            fail(key, f"unknown key (known: {', '.join(sorted(_KEYS))})")
    for key in ("robot", "kind", "team_bus"):
        if not isinstance(data.get(key), str) or not data[key]:
            fail(key, "required, a non-empty string")
    if not ID.fullmatch(data["robot"]):
        fail("robot", "letters, digits, '_' and '-' only (it is part of channel names)")
    if data["kind"] not in KINDS:
        fail("kind", f"one of {', '.join(KINDS)}, not {data['kind']!r}")
    if "tls=" in data["team_bus"]:         # a file's folder, as the key files: of the config
        data = {**data, "team_bus": _beside(data["team_bus"], source)}
    for key in ("team_bus", "local_bus"):
        if key in data:
            try:
                check_url(data[key])
                if key == "local_bus" and scheme(data[key]) == "zenoh":
                    raise ConfigError("a robot's own bus is LCM (udpm://GROUP:PORT?ttl=0)")
            except ConfigError as exc:
                fail(key, str(exc))
    numbers = {}
    for key in ("lease_s", "announce_period_s", "ack_timeout_s"):
        if key in data:
            value = data[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
                fail(key, f"a positive number of seconds, not {value!r}")
            numbers[key] = float(value)
    if numbers.get("announce_period_s", 2.0) * 2 > numbers.get("lease_s", 6.0):
        fail("announce_period_s", "at most half of lease_s, or one lost announce expires "
             "the robot")
    deadlines = {}
    for name, value in (data.get("deadlines") or {}).items():
        iface, _, meth = str(name).partition(".")
        try:
            catalogue.method(iface, meth)
        except KeyError as exc:
            fail(f"deadlines.{name}", exc.args[0])
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
            fail(f"deadlines.{name}", f"a positive number of seconds, not {value!r}")
        deadlines[name] = float(value)
    providers = {}
    raw = data.get("providers") or {}
    if not isinstance(raw, dict):
        fail("providers", "a mapping of interface names to how to reach them")
    interfaces = {i.name for i in catalogue.CATALOGUE}
    for iface, spec in raw.items():
        key = f"providers.{iface}"
        if iface not in interfaces:
            fail(key, f"not a catalogue interface (known: {', '.join(sorted(interfaces))})")
        if not isinstance(spec, dict):
            fail(key, "a mapping such as {ros: behaviours}")
        vias = [v for v in PROVIDER_KINDS if v in spec]
        if len(vias) != 1:
            fail(key, f"exactly one of {', '.join(PROVIDER_KINDS)}")
        via = vias[0]
        address = spec[via]
        if not isinstance(address, str) or not address:
            fail(f"{key}.{via}", "a non-empty string")
        if via == "lcm" and "local_bus" not in data:
            fail(f"{key}.lcm", "an LCM provider needs 'local_bus'")
        if via == "lcm" and not ID.fullmatch(address):
            fail(f"{key}.lcm", "an LCM target id: letters, digits, '_' and '-'")
        if via == "builtin" and address not in BUILTINS:
            fail(f"{key}.builtin", f"one of {', '.join(BUILTINS)}")
        options = {k: v for k, v in spec.items() if k != via}
        providers[iface] = ProviderConfig(iface, via, address, types.MappingProxyType(options))
    files = {}
    for key, what in (("team_key_file", "the team key file (mrtm-keygen PATH)"),
                      ("identity_file", "this robot's identity (mrtm-keygen robot NAME FILE)"),
                      ("roster_file", "the team roster (mrtm-keygen roster ...)")):
        path = data.get(key)
        if path is not None:
            if not isinstance(path, str) or not path:
                fail(key, f"the path of {what}")
            if source != "<config>" and not Path(path).is_absolute():
                path = str(Path(source).parent / path)
        files[key] = path
    if bool(files["identity_file"]) != bool(files["roster_file"]):
        fail("identity_file" if files["roster_file"] else "roster_file",
             "identity_file and roster_file go together (each robot signs as itself, "
             "under the team roster)")
    if files["roster_file"] and data["kind"] == "agent" and files["team_key_file"]:
        fail("team_key_file", "an agent reads no visitor's data: under a roster it holds no "
             "team key (the key that seals it)")
    if files["roster_file"] and data["kind"] != "agent" and not files["team_key_file"]:
        fail("team_key_file", "needed with roster_file: visitors' data is sealed with keys "
             "derived from the team key")
    previous = data.get("previous_team_key_files") or []
    if not isinstance(previous, list) or not all(isinstance(p, str) and p for p in previous):
        fail("previous_team_key_files", "a list of key file paths")
    if previous and not files["team_key_file"]:
        fail("previous_team_key_files", "goes with team_key_file (the key now)")
    previous = tuple(p if Path(p).is_absolute() or source == "<config>"
                     else str(Path(source).parent / p) for p in previous)
    languages = data.get("languages", list(DEFAULT))
    if not isinstance(languages, list) or not languages or not all(
            isinstance(code, str) and code in SPOKEN for code in languages):
        fail("languages", f"a list of the languages the team speaks ({', '.join(SPOKEN)}), "
             f"not {languages!r}")
    bids = parse_rule(data.get("bids"), f"{source}: key 'bids'")
    prefix = data.get("local_prefix", channels.LOCAL_PREFIX)
    if not isinstance(prefix, str) or not prefix or prefix == channels.TEAM_PREFIX:
        fail("local_prefix", f"a channel prefix other than the team bus's "
             f"{channels.TEAM_PREFIX}")
    return BridgeConfig(robot=data["robot"], kind=data["kind"], team_bus=data["team_bus"],
                        providers=types.MappingProxyType(providers),
                        deadlines=types.MappingProxyType(deadlines),
                        local_bus=data.get("local_bus"), local_prefix=prefix,
                        previous_team_key_files=previous,
                        languages=tuple(dict.fromkeys(languages)), bids=bids,
                        source=source, **files,
                        **numbers)


def derived_config(name: str, dest_dir, robot: str | None = None, local_bus: str | None = None,
                   **changes) -> Path:
    """Write ``dest_dir/<robot>.yaml``: the shipped ``config/<name>.yaml`` with ``changes``
    (its own bus URLs, key file, timing ...) for a test, a demo or a benchmark. A new
    ``local_bus`` only replaces one the robot has; directory tables become absolute."""
    data = yaml.safe_load(config_path(f"{name}.yaml").read_text())
    data.update(changes)
    if robot:
        data["robot"] = robot
    if local_bus and "local_bus" in data:
        data["local_bus"] = local_bus
    for spec in (data.get("providers") or {}).values():
        if "table" in spec:
            spec["table"] = str(config_path(spec["table"]))
    path = Path(dest_dir) / f"{data['robot']}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data))
    return path
