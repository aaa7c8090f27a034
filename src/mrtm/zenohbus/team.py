"""Zenoh URLs for a team: each robot (or tool) listens on a port of its own host and lists
every other one's, as a deployment's configs would (README, Separate machines)."""
from __future__ import annotations

from typing import Mapping

__all__ = ["peer_urls", "PORT", "STEP"]

#: The first robot's port, and the gap between robots (a robot's later processes take the
#: ports after its own: mrtm.zenohbus.transport.PORT_RANGE).
PORT, STEP = 7447, 10


def peer_urls(names, hosts: Mapping[str, str] | str = "127.0.0.1", port: int = PORT,
              step: int = STEP) -> dict[str, str]:
    """``name -> zenoh: URL``: the i-th name listens on ``hosts[name]:port + i * step`` and
    connects to every other one. ``hosts`` is one host for all, or one per name."""
    names = list(names)
    host = (lambda n: hosts) if isinstance(hosts, str) else hosts.__getitem__
    endpoints = {n: f"tcp/{host(n)}:{port + i * step}" for i, n in enumerate(names)}
    return {n: f"zenoh:?listen={endpoints[n]}&connect="
               + ",".join(e for m, e in endpoints.items() if m != n)
            for n in names}
