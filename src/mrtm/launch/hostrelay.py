"""A relay from the loopback of the machine's own network into the private namespace the
robots run in (``launch_scripts/isolated``), so that the user's browser reaches a page
served there.

The namespace ``launch_scripts/isolated`` was started from is the one its process's parent
still runs in (``unshare`` and ``exec`` keep the process id): a shell, ``make``, a test. A
thread enters it (``setns`` is per thread), opens the listening socket on its 127.0.0.1,
and leaves; every connection accepted there is relayed, byte for byte, to a connection
made inside the private namespace. Only those relayed TCP connections cross; the robots'
own traffic (the LCM buses, ROS) never leaves the namespace.
"""
from __future__ import annotations

import errno
import logging
import os
import socket
import threading
from urllib.parse import urlsplit

from mrtm.launch.netns import enter_netns

__all__ = ["HostRelay", "parent_netns", "relay_to_parent"]

log = logging.getLogger(__name__)
#: Ports tried after the asked one is taken, before any free port.
TRIES = 10
#: Seconds a relayed direction may stay silent before it is given up.
IDLE_S = 60.0
#: Connections relayed at once; one more is closed at once (each holds two threads).
MAX_CONNECTIONS = 64


def parent_netns(pid: int | None = None) -> str | None:
    """The path of the network namespace of this process's parent, when it is not this
    process's own (else the parent already reaches what this process serves)."""
    path = f"/proc/{pid or os.getppid()}/ns/net"
    try:
        if os.stat(path).st_ino == os.stat("/proc/self/ns/net").st_ino:
            return None
    except OSError:
        return None
    return path


def relay_to_parent(url: str, host_port: int, **limits) -> tuple[str, "HostRelay | None"]:
    """``(the URL that works where this process was started from, the relay)`` for a page
    served here at ``url`` (``http://127.0.0.1:PORT/``); no relay when the parent shares
    this namespace. ``limits``: ``HostRelay``'s ``idle_s`` and ``max_connections``."""
    netns = parent_netns()
    if netns is None:
        return url, None
    relay = HostRelay(urlsplit(url).port, host_port, netns, **limits)
    return relay.start(), relay


class HostRelay:
    """Listens on 127.0.0.1:``host_port`` in ``netns`` (the next free port if it is
    taken) and forwards each connection to 127.0.0.1:``target_port`` in the caller's
    namespace. ``start()`` returns the URL that works in ``netns``."""

    def __init__(self, target_port: int, host_port: int, netns: str, idle_s: float = IDLE_S,
                 max_connections: int = MAX_CONNECTIONS):
        self.target = ("127.0.0.1", target_port)
        self.host_port = host_port
        self.idle_s = idle_s
        self._slots = threading.BoundedSemaphore(max_connections)
        self.netns = netns
        self.port: int | None = None
        self._stop = threading.Event()
        self._open: set[socket.socket] = set()
        self._lock = threading.Lock()

    def start(self) -> str:
        box: dict = {}
        t = threading.Thread(target=self._listen, args=(box,), name="relay-listen")
        t.start()
        t.join()
        if "error" in box:
            raise box["error"]
        self._listener = box["socket"]
        self.port = self._listener.getsockname()[1]
        threading.Thread(target=self._accept, daemon=True, name="relay-accept").start()
        return f"http://127.0.0.1:{self.port}/"

    def _listen(self, box: dict) -> None:
        """In a thread of its own that enters ``netns`` and is never used again."""
        try:
            enter_netns(self.netns, "the machine's network")
            ports = [self.host_port + i for i in range(TRIES)] if self.host_port else []
            for port in [*ports, 0]:
                s = socket.socket()
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                try:
                    s.bind(("127.0.0.1", port))
                except OSError as exc:
                    s.close()
                    if exc.errno != errno.EADDRINUSE:
                        raise
                    continue
                s.listen(16)
                s.settimeout(0.5)
                box["socket"] = s
                return
        except Exception as exc:  # handed to the caller's thread
            box["error"] = exc

    def _accept(self) -> None:
        while not self._stop.is_set():
            try:
                outside, _ = self._listener.accept()
            except socket.timeout:
                continue
            except OSError:
                return
            if not self._slots.acquire(blocking=False):
                log.debug("relay: %d connections at once: one more closed", MAX_CONNECTIONS)
                outside.close()
                continue
            threading.Thread(target=self._serve_one, args=(outside,), daemon=True,
                             name="relay-conn").start()

    def _serve_one(self, outside: socket.socket) -> None:
        try:
            self._serve(outside)
        finally:
            self._slots.release()

    def _serve(self, outside: socket.socket) -> None:
        """One connection: made inside (this thread's namespace), copied both ways, each
        way given up after ``idle_s`` of silence."""
        outside.settimeout(self.idle_s)
        try:
            inside = socket.create_connection(self.target, timeout=5)
        except OSError as exc:
            log.warning("relay: cannot reach %s:%d: %s", *self.target, exc)
            outside.close()
            return
        inside.settimeout(self.idle_s)
        with self._lock:
            self._open.update((outside, inside))
        back = threading.Thread(target=_copy, args=(inside, outside), daemon=True,
                                name="relay-back")
        back.start()
        _copy(outside, inside)
        back.join()
        with self._lock:
            self._open.difference_update((outside, inside))
        outside.close()
        inside.close()

    def close(self) -> None:
        self._stop.set()
        if getattr(self, "_listener", None) is not None:
            self._listener.close()
        with self._lock:
            for s in self._open:
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
                s.close()
            self._open.clear()


def _copy(src: socket.socket, dst: socket.socket) -> None:
    """``src`` to ``dst`` until ``src`` ends, then end ``dst``'s sending side too."""
    try:
        while data := src.recv(65536):
            dst.sendall(data)
        dst.shutdown(socket.SHUT_WR)
    except OSError:
        pass
