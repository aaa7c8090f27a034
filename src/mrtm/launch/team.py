"""Watch a team bus from a test: wait until robots are registered, or have left.

``TeamWatcher`` listens in the test's own process. ``WatcherProcess`` runs one as a process
(``python -m mrtm.launch.team URL KEY``, which prints the registry as JSON lines) where a
test needs it inside another host: a Zenoh session's I/O runs on threads of its runtime,
which stay in the network namespace the process's first session was opened in, so several
hosts' Zenoh sessions cannot share one test process.
"""
from __future__ import annotations

import json
import sys
import threading
import time
from types import SimpleNamespace

from mrtm.core.errors import MrtmError
from mrtm.wire.listeners import TeamListener
from mrtm.wire.opener import open_team_bus

__all__ = ["TeamWatcher", "WatcherProcess", "main"]


class TeamWatcher(TeamListener):
    """A passive registry of the team bus ``url`` with a transport of its own (it never
    announces); ``status=True`` keeps the guides' status too."""

    def __init__(self, url: str, key_file: str | None = None, status: bool = False,
                 identity_file: str | None = None, roster_file: str | None = None, **kw):
        bus = open_team_bus(url, "watcher", key_file, identity_file=identity_file,
                            roster_file=roster_file)
        super().__init__(bus.transport, status=status, sealer=bus.sealer, **kw)
        try:
            self.probe(bus.sender)
        except MrtmError:          # under a roster without an identity: it only listens
            pass


class WatcherProcess:
    """A ``TeamWatcher`` in its own process, started by ``popen(argv, log)`` (a host's
    ``popen``); ``robots()`` maps ids to objects with ``available``, ``kind``,
    ``provides``, as the process last printed them; ``largest_gap`` tells how long a robot
    went unheard (every announce heard is printed with its ``time.monotonic()``, which is
    the machine's, shared by every process and namespace)."""

    def __init__(self, popen, url: str, key_file: str | None, log_path):
        argv = [sys.executable, "-m", "mrtm.launch.team", url] + ([key_file] if key_file else [])
        self.proc = popen(argv, log_path)
        self._robots: dict = {}
        self._heard: dict[str, list[float]] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._follow, daemon=True)
        self._thread.start()

    def _follow(self) -> None:
        seen = 0
        while not self._stop.is_set():
            text = self.proc.output()
            lines = text[:text.rfind("\n") + 1].splitlines()     # whole lines only
            for line in lines[seen:]:
                if not line.startswith("{"):
                    continue
                event = json.loads(line)
                with self._lock:
                    if "heard" in event:
                        self._heard.setdefault(event["heard"], []).append(event["at"])
                    else:
                        self._robots = {r: SimpleNamespace(**a)
                                        for r, a in event["robots"].items()}
            seen = len(lines)
            time.sleep(0.02)

    def robots(self) -> dict:
        with self._lock:
            return dict(self._robots)

    def largest_gap(self, robot: str, start: float, end: float) -> float:
        """The longest time in ``[start, end]`` (monotonic seconds) between two announces
        of ``robot`` heard here, counting from the last one before ``start`` to the first
        one after ``end``; infinite when it was not heard on both sides."""
        with self._lock:
            heard = sorted(self._heard.get(robot, ()))
        before = [t for t in heard if t <= start]
        after = [t for t in heard if t >= end]
        if not before or not after:
            return float("inf")
        times = [before[-1], *(t for t in heard if start < t < end), after[0]]
        return max(b - a for a, b in zip(times, times[1:]))

    wait_for = TeamListener.wait_for
    wait_gone = TeamListener.wait_gone

    def close(self) -> None:
        self._stop.set()
        self.proc.stop()


def main(argv=None) -> int:
    """``python -m mrtm.launch.team URL [KEY]``: the registry, one JSON line per change,
    and a line for each announce heard."""
    args = sys.argv[1:] if argv is None else argv
    out = threading.Lock()          # lines from the receive thread and this one

    def emit(event: dict) -> None:
        line = json.dumps(event)
        with out:
            print(line, flush=True)

    def heard(robot: str) -> None:
        emit({"heard": robot, "at": time.monotonic()})
    watcher = TeamWatcher(args[0], args[1] if len(args) > 1 else None, on_heard=heard)
    last = None
    try:
        while True:
            robots = {r: {"available": a.available, "kind": a.kind,
                          "provides": sorted(a.provides)}
                      for r, a in watcher.robots().items()}
            if robots != last:
                emit({"robots": robots})
                last = robots
            time.sleep(0.02)
    except KeyboardInterrupt:
        pass
    finally:
        watcher.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
