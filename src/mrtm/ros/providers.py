"""A CoBot's own behaviour nodes as MRTM providers: ROS service calls with a deadline."""
from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout

import rospy

from mrtm.core import trace
from mrtm.core.deadlines import left
from mrtm.core.errors import ProviderFailed, Timeout
from mrtm.ros.services import request_from_args, result_from_response, service_name, srv_class

__all__ = ["RosServiceProvider"]


class RosServiceProvider:
    """Calls ``<prefix>/<Interface>/<method>`` in the node's namespace. A call that has
    not answered by the deadline is a ``Timeout`` (rospy has no call timeout, so the
    call runs on a worker and the caller stops waiting). Each worker thread keeps a
    persistent connection per service (rospy's are not thread-safe); a broken one is
    dropped and the call made once more on a fresh connection."""

    def __init__(self, prefix: str, pool: ThreadPoolExecutor):
        self.prefix = prefix
        self._pool = pool
        self._local = threading.local()

    def _call(self, m, req):
        proxies = self._local.__dict__.setdefault("proxies", {})
        for attempt in (1, 2):
            proxy = proxies.get(m.qualname)
            if proxy is None:
                proxy = proxies[m.qualname] = rospy.ServiceProxy(
                    service_name(self.prefix, m), srv_class(m), persistent=True)
            try:
                trace.mark("ros-client", "call")
                res = proxy.call(req)
                trace.mark("ros-client", "returned")
                return res
            except (rospy.ServiceException, rospy.exceptions.TransportException, OSError):
                proxies.pop(m.qualname, None)
                proxy.close()
                if attempt == 2:
                    raise

    def __call__(self, m, args, deadline: float) -> dict:
        """The service's result; it gets ``deadline`` (absolute, on the wall clock), and a
        Timeout comes at it."""
        req = request_from_args(m, args, deadline)
        name = rospy.resolve_name(service_name(self.prefix, m))
        trace.mark("ros-client", "to worker")
        future = self._pool.submit(self._call, m, req)
        try:
            res = future.result(timeout=left(deadline, time.time()))
            trace.mark("ros-client", "back")
        except FutureTimeout:
            raise Timeout(f"{name} did not answer before the deadline") from None
        except rospy.ServiceException as exc:
            raise ProviderFailed(f"{name}: {exc}") from None
        return result_from_response(m, res)
