"""Watch a team bus from a test: wait until robots are registered, or have left."""
from __future__ import annotations

import time

from mrtm.bridge import channels
from mrtm.core.registry import Registry
from mrtm.lcmbus import codec
from mrtm.lcmbus.team_bus import open_team_bus


class TeamWatcher:
    """A passive registry of the team bus ``url`` (it never announces itself)."""

    def __init__(self, url: str, key_file: str | None = None):
        self.registry = Registry(codec.wire_fingerprints())
        self.transport = open_team_bus(url, "watcher", key_file)
        self.transport.subscribe(channels.ANNOUNCE, self._on_announce)
        self.transport.publish(channels.PROBE, codec.encode_probe("watcher", 0))

    def _on_announce(self, channel, data):
        kind, a = codec.decode(data)
        if isinstance(a, codec.Leaving):
            self.registry.remove(a)
        else:
            self.registry.update(a, time.time())

    def robots(self) -> dict:
        return {e.robot_id: e.announce for e in self.registry.entries(time.time())}

    def wait_for(self, robots, timeout: float = 15.0) -> dict:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            live = self.robots()
            if set(robots) <= set(live):
                return live
            time.sleep(0.05)
        raise TimeoutError(f"robots {sorted(set(robots) - set(self.robots()))} did not "
                           f"announce within {timeout} s (live: {sorted(self.robots())})")

    def wait_gone(self, robot: str, timeout: float) -> float:
        """Seconds until ``robot`` left the registry; TimeoutError past ``timeout``."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if robot not in self.robots():
                return time.monotonic() - t0
            time.sleep(0.05)
        raise TimeoutError(f"{robot} still registered after {timeout} s")

    def close(self):
        self.transport.close()
