"""Watch a team bus from a test: wait until robots are registered, or have left."""
from __future__ import annotations

from mrtm.teambus.listeners import TeamListener
from mrtm.teambus.transports import open_team_bus

__all__ = ["TeamWatcher"]


class TeamWatcher(TeamListener):
    """A passive registry of the team bus ``url`` with a transport of its own (it never
    announces); ``status=True`` keeps the guides' status too."""

    def __init__(self, url: str, key_file: str | None = None, status: bool = False, **kw):
        super().__init__(open_team_bus(url, "watcher", key_file), status=status, **kw)
        self.probe("watcher")
