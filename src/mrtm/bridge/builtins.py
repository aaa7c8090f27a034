"""A robot's providers from its config: the ones that run inside the MRTM process itself
(``providers: {X: {builtin: name}}``), and the others through the robot's edge (ROS
services on a CoBot, its local LCM bus on Tank)."""
from __future__ import annotations

from pathlib import Path

from mrtm.behaviours.directory import Directory
from mrtm.catalogue import bind
from mrtm.bridge.config import ConfigError, ProviderConfig
from mrtm.paths import config_path

__all__ = ["make_builtin", "object_provider", "build_providers"]


def object_provider(interface: str, obj):
    """A Provider serving ``interface`` with ``obj`` (``catalogue.bind``)."""
    bound = {m.name: fn for m, fn in bind(interface, obj).items()}

    def provide(m, args, deadline):
        return bound[m.name](args)
    return provide


def make_builtin(pc: ProviderConfig, source: str):
    if pc.address == "directory":
        table = pc.options.get("table", "directory.yaml")
        path = Path(table) if Path(table).is_absolute() else \
            (Path(source).parent / table if (Path(source).parent / table).exists()
             else config_path(str(table)))
        try:
            return object_provider(pc.interface, Directory.load(path))
        except (OSError, ValueError) as exc:
            raise ConfigError(f"{source}: key 'providers.{pc.interface}.table': {exc}") from None
    raise ConfigError(f"{source}: key 'providers.{pc.interface}.builtin': unknown "
                      f"{pc.address!r}")


def build_providers(config, edge: str, make, robot: str) -> dict:
    """``{interface: provider}`` of ``config``: a builtin made here, one reached through
    the robot's ``edge`` (``ros`` or ``lcm``) by ``make(provider_config)``; ConfigError
    naming the key of any other, ``robot`` saying what kind of robot this is."""
    providers = {}
    for iface, pc in config.providers.items():
        if pc.via == "builtin":
            providers[iface] = make_builtin(pc, config.source)
        elif pc.via == edge:
            providers[iface] = make(pc)
        else:
            raise ConfigError(f"{config.source}: key 'providers.{iface}': {robot} reaches "
                              f"its providers over {edge.upper()} or builtin, not "
                              f"{pc.via.upper()}")
    return providers
