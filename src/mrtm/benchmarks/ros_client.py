"""A plain rospy client timing one service: ``python -m mrtm.benchmarks.ros_client
SERVICE INTERFACE.METHOD N ARG=VALUE...``; prints the round-trip times (s) as JSON. With
``MRTM_BENCH_SEAL_CONFIG`` (a bridge config) each call's sealed arguments are sealed with
its team key inside the timed call, as the tour guide seals what it says."""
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
    seal = os.environ.get("MRTM_BENCH_SEAL_CONFIG")
    if seal:
        from mrtm.bridge.config import load_config
        from mrtm.wire.codec import seal_args
        from mrtm.wire.opener import config_sealer
        sealer = config_sealer(load_config(seal))

        def request():
            return request_from_args(m, seal_args(m, args, sealer))
    else:
        plain = request_from_args(m, args)

        def request():
            return plain
    for _ in range(20):                  # warm-up: connection, first imports
        result_from_response(m, proxy.call(request()))
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        result_from_response(m, proxy.call(request()))
        samples.append(time.perf_counter() - t0)
    print(json.dumps(samples))
    return 0


if __name__ == "__main__":
    sys.exit(main())
