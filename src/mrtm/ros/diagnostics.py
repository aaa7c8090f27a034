"""An MRTM's health as ``diagnostic_msgs/DiagnosticArray``, for ``/diagnostics``.

Three statuses, named ``<robot> mrtm: <part>`` with the robot as hardware id:

* ``team bus``: messages and bytes sent and received, drops by reason (``bus_fields``);
  WARN when ``drops_warn`` messages or more were dropped within the last ``window_s``,
  ERROR from ``drops_error``.
* ``registry``: the robots known and each one's lease left; WARN when fewer than
  ``min_robots`` others are known, or one's lease is down to ``lease_warn_ratio`` of it
  (its announces are being lost).
* ``calls``: calls waiting for a reply; WARN from ``pending_warn``, ERROR from
  ``pending_error``.

The thresholds are the node's private parameter ``~diagnostics`` (a dict of these names).
"""
from __future__ import annotations

import dataclasses
import time
from collections import deque
from dataclasses import dataclass
from typing import Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from mrtm.core.errors import ConfigError

__all__ = ["Thresholds", "DropWindow", "assess", "to_message", "OK", "WARN", "ERROR"]

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


@dataclass(frozen=True)
class Thresholds:
    drops_warn: int = 1
    drops_error: int = 100
    window_s: float = 10.0
    min_robots: int = 0
    lease_warn_ratio: float = 0.25
    pending_warn: int = 50
    pending_error: int = 500

    @classmethod
    def from_param(cls, value: Mapping | None, source: str = "~diagnostics") -> "Thresholds":
        """From the ``~diagnostics`` parameter; ConfigError names a bad key or value."""
        if value is None:
            return cls()
        if not isinstance(value, Mapping):
            raise ConfigError(f"{source}: a dict of thresholds, not {value!r}")
        fields = {f.name: f.type for f in dataclasses.fields(cls)}
        out = {}
        for key, v in value.items():
            if key not in fields:
                raise ConfigError(f"{source}/{key}: unknown threshold (one of "
                                  f"{', '.join(fields)})")
            kind = float if fields[key] == "float" else int
            try:
                out[key] = kind(v)
            except (TypeError, ValueError):
                raise ConfigError(f"{source}/{key}: a number, not {v!r}") from None
            if out[key] < 0:
                raise ConfigError(f"{source}/{key}: must not be negative ({v!r})")
        t = cls(**out)
        if t.drops_error < t.drops_warn or t.pending_error < t.pending_warn:
            raise ConfigError(f"{source}: an ERROR threshold below its WARN threshold")
        return t


class DropWindow:
    """How many messages were dropped within the last ``window_s``, from running totals."""

    def __init__(self, window_s: float, clock=time.monotonic):
        self.window_s = window_s
        self.clock = clock
        self._samples: deque[tuple[float, int]] = deque()

    def add(self, total: int) -> int:
        """Record the running total now; the drops since ``window_s`` ago."""
        now = self.clock()
        self._samples.append((now, total))
        while len(self._samples) > 1 and self._samples[1][0] <= now - self.window_s:
            self._samples.popleft()
        return total - self._samples[0][1]


def _level(value: float, warn: float, error: float | None = None) -> int:
    if error is not None and value >= error:
        return ERROR
    return WARN if value >= warn else OK


def assess(robot: str, bus: Mapping, recent_drops: int, registry: list[tuple[str, float, float]],
           pending: int, t: Thresholds) -> list[tuple[int, str, str, dict]]:
    """(level, name, message, values) of each status. ``bus``: ``bus_fields``;
    ``registry``: (robot, lease left, lease) of each other robot known."""
    drops = dict(zip(bus["drop_reasons"], bus["drop_counts"]))
    level = _level(recent_drops, t.drops_warn, t.drops_error) if t.drops_warn else OK
    message = (f"{recent_drops} dropped in the last {t.window_s:g} s"
               f" ({', '.join(f'{r} {n}' for r, n in sorted(drops.items()))} in all)"
               if recent_drops else "no drops" if not drops else
               f"no drops in the last {t.window_s:g} s")
    values = {k: bus[k] for k in ("messages_sent", "bytes_sent", "messages_received",
                                  "bytes_received")}
    values["dropped_recently"] = recent_drops
    values.update({f"dropped.{r}": n for r, n in sorted(drops.items())})
    out = [(level, f"{robot} mrtm: team bus", message, values)]

    low = [r for r, left, lease in registry if lease > 0 and left < t.lease_warn_ratio * lease]
    level = WARN if len(registry) < t.min_robots or low else OK
    message = f"{len(registry)} other robots" + (
        f"; leases running out: {', '.join(low)}" if low else "") + (
        f" (fewer than {t.min_robots})" if len(registry) < t.min_robots else "")
    values = {"robots": len(registry), **{f"lease_left.{r}": round(left, 2)
                                          for r, left, _ in registry}}
    out.append((level, f"{robot} mrtm: registry", message, values))

    out.append((_level(pending, t.pending_warn, t.pending_error), f"{robot} mrtm: calls",
                f"{pending} calls waiting for a reply", {"pending": pending}))
    return out


def to_message(robot: str, statuses, stamp) -> DiagnosticArray:
    """The DiagnosticArray of ``assess``'s statuses."""
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    for level, name, message, values in statuses:
        msg.status.append(DiagnosticStatus(
            level=level, name=name, message=message,
            hardware_id=robot, values=[KeyValue(k, str(v)) for k, v in values.items()]))
    return msg
