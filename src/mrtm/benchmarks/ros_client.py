"""A plain rospy client timing one service: ``python -m mrtm.benchmarks.ros_client
SERVICE INTERFACE.METHOD N ARG=VALUE...``; prints the round-trip times (s) as JSON."""
from __future__ import annotations

import json
import os
import sys
import time


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    service, qualname, n = argv[0], argv[1], int(argv[2])
    args = dict(a.split("=", 1) for a in argv[3:])
    import rospy

    from mrtm.catalogue import method
    from mrtm.ros.services import request_from_args, result_from_response, srv_class

    m = method(*qualname.split("."))
    rospy.wait_for_service(service, timeout=20)
    persistent = os.environ.get("MRTM_BENCH_PERSISTENT", "1") == "1"
    proxy = rospy.ServiceProxy(service, srv_class(m), persistent=persistent)
    req = request_from_args(m, args)
    for _ in range(20):                  # warm-up: connection, first imports
        result_from_response(m, proxy.call(req))
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        result_from_response(m, proxy.call(req))
        samples.append(time.perf_counter() - t0)
    print(json.dumps(samples))
    return 0


if __name__ == "__main__":
    sys.exit(main())
