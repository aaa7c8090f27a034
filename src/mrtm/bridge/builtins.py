"""Providers that run inside the MRTM process itself (``providers: {X: {builtin: name}}``)."""
from __future__ import annotations

from pathlib import Path

from mrtm.behaviours.directory import Directory
from mrtm.catalogue import bind
from mrtm.bridge.config import ConfigError, ProviderConfig
from mrtm.paths import config_path

__all__ = ["make_builtin", "object_provider"]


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
