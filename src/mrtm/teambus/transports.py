"""Team-bus transports by their URL's scheme: the bare bus, bytes on channels (signing,
sealing and the roster are added above it, by ``mrtm.wire.opener``).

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

__all__ = ["TRANSPORTS", "check_url", "open_transport", "scheme"]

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
