"""A CoBot's own behaviour nodes as MRTM providers: ROS service calls with a deadline."""
from __future__ import annotations

import heapq
import itertools
import socket
import threading
import time

import rospy

from mrtm.core import trace
from mrtm.core.deadlines import left
from mrtm.core.errors import ProviderFailed, Timeout
from mrtm.ros.services import request_from_args, result_from_response, service_name, srv_class

__all__ = ["RosServiceProvider", "Watchdog"]


class Watchdog:
    """Cuts the connection of a ROS call still waiting at its deadline, from one thread.

    rospy has no call timeout, and resets a socket's own timeout on every receive; a
    ``shutdown`` of the socket wakes the blocked receive with an error instead. The thread
    sleeps until the earliest deadline, so a call costs a heap push, no hand-off."""

    def __init__(self, clock=time.monotonic):
        self._clock = clock
        self._heap: list[tuple[float, int, object]] = []
        self._live: dict[int, object] = {}          # call -> its proxy, while it runs
        self._ids = itertools.count()
        self._cv = threading.Condition()
        self._thread: threading.Thread | None = None
        self.cut = 0                                 # connections cut at a deadline

    def watch(self, at: float, proxy) -> int:
        """Cut ``proxy``'s connection at ``at`` (this clock) unless ``done`` comes first."""
        with self._cv:
            call = next(self._ids)
            self._live[call] = proxy
            heapq.heappush(self._heap, (at, call, proxy))
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, daemon=True,
                                                name="ros-deadlines")
                self._thread.start()
            elif self._heap[0][1] == call:
                self._cv.notify()                    # earlier than what it sleeps for
        return call

    def done(self, call: int) -> bool:
        """The call ended; False if its connection was cut at the deadline."""
        with self._cv:
            return self._live.pop(call, None) is not None

    def _run(self) -> None:
        while True:
            with self._cv:
                while self._heap and self._heap[0][1] not in self._live:
                    heapq.heappop(self._heap)       # ended before its deadline
                if not self._heap:
                    self._cv.wait()
                    continue
                at, call, proxy = self._heap[0]
                wait = at - self._clock()
                if wait > 0:
                    self._cv.wait(wait)
                    continue
                heapq.heappop(self._heap)
                del self._live[call]
                self.cut += 1
            sock = getattr(getattr(proxy, "transport", None), "socket", None)
            if sock is not None:
                try:
                    sock.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass


class RosServiceProvider:
    """Calls ``<prefix>/<Interface>/<method>`` in the node's namespace, in the caller's
    thread, on a persistent connection that thread keeps per service (rospy's are not
    thread-safe). A call that has not answered by the deadline has its connection cut by
    the ``Watchdog`` and is a ``Timeout``; a connection found broken is dropped and the
    call made once more on a fresh one."""

    def __init__(self, prefix: str, watchdog: Watchdog | None = None):
        self.prefix = prefix
        self.watchdog = watchdog or Watchdog()
        self._local = threading.local()

    def _proxy(self, m):
        proxies = self._local.__dict__.setdefault("proxies", {})
        proxy = proxies.get(m.qualname)
        if proxy is None:
            proxy = proxies[m.qualname] = rospy.ServiceProxy(
                service_name(self.prefix, m), srv_class(m), persistent=True)
        return proxy

    def _drop(self, m, proxy) -> None:
        self._local.proxies.pop(m.qualname, None)
        proxy.close()

    def __call__(self, m, args, deadline: float) -> dict:
        """The service's result; it gets ``deadline`` (absolute, on the wall clock), and a
        Timeout comes at it."""
        req = request_from_args(m, args, deadline)
        for attempt in (1, 2):
            proxy = self._proxy(m)
            call = self.watchdog.watch(time.monotonic() + left(deadline, time.time()), proxy)
            try:
                trace.mark("ros-client", "call")
                res = proxy.call(req)
                trace.mark("ros-client", "returned")
            except (rospy.ServiceException, rospy.exceptions.TransportException,
                    OSError) as exc:
                in_time = self.watchdog.done(call)
                self._drop(m, proxy)
                if not in_time:
                    raise Timeout(f"{rospy.resolve_name(service_name(self.prefix, m))} "
                                  "did not answer before the deadline") from None
                if attempt == 2:
                    raise ProviderFailed(f"{rospy.resolve_name(service_name(self.prefix, m))}"
                                         f": {exc}") from None
                continue
            if not self.watchdog.done(call):      # answered as the connection was cut
                self._drop(m, proxy)
            return result_from_response(m, res)
        raise AssertionError("unreachable")
