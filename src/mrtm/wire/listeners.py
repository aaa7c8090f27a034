"""The team-bus listeners every part shares.

* ``TeamListener``: the team as announces tell it (a registry), and, if asked, what every
  guide reports (``MRTM_GUIDE_STATUS``). The MRTM keeps its registry with one; so do
  ``mrtm-team``, the Robot Guide Interface, the demo and the tests.
* ``GuideLink``: a tour guide's side of the bus: exchange messages to and from the other
  guides, its status and records out, the guides' status and records and the operators'
  commands in.

Messages that do not decode are dropped and counted in the transport's counters.
"""
from __future__ import annotations

import logging
import os
import threading
import time
from typing import Callable

from mrtm.collab.status import GuideCommand, GuideStatus
from mrtm.core.registry import Announce, Registry
from mrtm.teambus import channels
from mrtm.wire import codec, collab_codec

__all__ = ["TeamListener", "GuideLink"]

log = logging.getLogger(__name__)


class TeamListener:
    """The registry of the team on ``transport``, kept from announces; passive (it never
    announces). ``me``: an id whose own announces are not taken (an MRTM's own).
    ``on_change()`` runs when a robot joins, changes its announce or leaves (not when it
    expires: ``expire`` reports those); ``on_heard(robot)`` runs for every announce taken.
    With ``status`` the guides' status is kept too and handed to ``on_status(status)``.
    ``clock``: epoch seconds (leases are timed on it)."""

    def __init__(self, transport, me: str | None = None, clock: Callable[[], float] = time.time,
                 status: bool = False, on_change: Callable[[], None] | None = None,
                 on_status: Callable[[GuideStatus], None] | None = None,
                 registry: Registry | None = None,
                 on_heard: Callable[[str], None] | None = None, sealer=None):
        self.transport = transport
        self.sealer = sealer
        self.me = me
        self.clock = clock
        self.registry = registry if registry is not None else Registry(codec.wire_fingerprints())
        self.on_change = on_change
        self.on_status = on_status
        self.on_heard = on_heard
        self._status: dict[str, tuple[GuideStatus, float]] = {}
        self._lock = threading.Lock()
        transport.subscribe(channels.ANNOUNCE, self._on_announce)
        if status:
            transport.subscribe(channels.STATUS, self._on_status)

    def probe(self, robot: str | None = None) -> None:
        """Ask every MRTM to announce now."""
        self.transport.publish(channels.PROBE, codec.encode_probe(
            robot or self.me or f"listener-{os.getpid()}", int(self.clock() * 1e6)))

    # -- what it heard ----------------------------------------------------------------

    def robots(self) -> dict[str, Announce]:
        """The live robots' announces, by id."""
        return {e.robot_id: e.announce for e in self.registry.entries(self.clock())}

    def statuses(self, max_age_s: float | None = None) -> dict[str, GuideStatus]:
        """The latest status of each guide (heard within ``max_age_s`` seconds)."""
        now = time.monotonic()
        with self._lock:
            return {r: s for r, (s, heard) in self._status.items()
                    if max_age_s is None or now - heard < max_age_s}

    def wait_for(self, robots, timeout: float = 15.0) -> dict[str, Announce]:
        """Until every one of ``robots`` is registered; TimeoutError naming who is not."""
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

    def close(self) -> None:
        """Close the transport (for a listener that owns it)."""
        self.transport.close()

    # -- receiving --------------------------------------------------------------------

    def _on_announce(self, channel: str, data: bytes) -> None:
        try:
            kind, value = codec.decode(data)
        except codec.DecodeError as exc:
            self.transport.counters.drop(exc.reason)
            return
        if kind != "announce":
            self.transport.counters.drop("wrong_channel")
            return
        robot = value if isinstance(value, codec.Leaving) else value.robot_id
        if robot == self.me:
            return
        if isinstance(value, codec.Leaving):
            changed = self.registry.remove(value)
        else:
            changed = self.registry.update(value, self.clock())
            if self.on_heard is not None:
                self.on_heard(robot)
        if changed and self.on_change is not None:
            self.on_change()

    def _on_status(self, channel: str, data: bytes) -> None:
        try:
            status = collab_codec.decode_status(data, self.sealer)
        except codec.DecodeError as exc:
            self.transport.counters.drop(exc.reason)
            return
        with self._lock:
            self._status[status.robot] = (status, time.monotonic())
        if self.on_status is not None:
            self.on_status(status)


class GuideLink:
    """Guide ``robot`` on ``transport``: ``send(msg)`` to another guide, ``publish(status)``;
    ``attach`` hands it what arrives (``sealer``: the team bus's, for visitors' data)."""

    def __init__(self, transport, robot: str, sealer=None):
        self.transport = transport
        self.robot = robot
        self.sealer = sealer

    def send(self, msg) -> None:
        self.transport.publish(channels.collab(msg.to),
                               collab_codec.encode(msg, self.sealer))

    def publish(self, status: GuideStatus) -> None:
        self.transport.publish(channels.STATUS,
                               collab_codec.encode_status(status, self.sealer))

    def publish_privacy(self, req) -> None:
        """A privacy message of this guide's own (``MRTM_PRIVACY``: whom it erased)."""
        self.transport.publish(channels.PRIVACY, collab_codec.encode_privacy(req))

    def publish_record(self, record) -> None:
        """An item told, a picture or a want (``MRTM_GUIDE_RECORD``)."""
        self.transport.publish(channels.RECORD,
                               collab_codec.encode_record(record, self.sealer))

    def publish_content(self, message) -> None:
        """A content change passed on, or what this guide has (``MRTM_CONTENT``)."""
        self.transport.publish(channels.CONTENT, collab_codec.encode_content(message))

    def attach(self, on_message: Callable, on_status: Callable[[GuideStatus], None],
               on_command: Callable[[GuideCommand], None] | None = None,
               on_privacy: Callable | None = None,
               on_record: Callable | None = None,
               on_content: Callable | None = None) -> None:
        """Exchange messages to this guide go to ``on_message``, every guide's status to
        ``on_status``, operator commands for this guide to ``on_command``; privacy requests
        (erase a visitor, whom do you hold) to ``on_privacy``, whose answer is published;
        the guides' records and wants to ``on_record``; content changes and haves to
        ``on_content``."""
        counters = self.transport.counters
        sealer = self.sealer

        def decoded(decode, handler):
            def receive(channel, data):
                try:
                    value = decode(data, sealer)
                except codec.DecodeError as exc:
                    counters.drop(exc.reason)
                    return
                handler(value)
            return receive

        self.transport.subscribe(channels.exactly(channels.collab(self.robot)),
                                 decoded(collab_codec.decode, on_message))
        self.transport.subscribe(channels.exactly(channels.STATUS),
                                 decoded(collab_codec.decode_status, on_status))
        if on_command is not None:
            def command(cmd: GuideCommand) -> None:
                if cmd.robot == self.robot:
                    on_command(cmd)
            self.transport.subscribe(channels.exactly(channels.command(self.robot)),
                                     decoded(collab_codec.decode_command, command))
        if on_record is not None:
            self.transport.subscribe(channels.exactly(channels.RECORD),
                                     decoded(collab_codec.decode_record, on_record))
        if on_content is not None:
            self.transport.subscribe(channels.exactly(channels.CONTENT),
                                     decoded(collab_codec.decode_content, on_content))
        if on_privacy is not None:
            def privacy(req) -> None:
                answer = on_privacy(req)
                if answer is not None:
                    self.transport.publish(channels.PRIVACY,
                                           collab_codec.encode_privacy(answer))
            self.transport.subscribe(channels.exactly(channels.PRIVACY),
                                     decoded(collab_codec.decode_privacy, privacy))
