"""A ROS node that serves Directory.people2office (slow for a name starting with "slow")
and calls it through RosServiceProvider; prints one JSON line of what each call gave."""
from __future__ import annotations

import json
import threading
import time

import rospy

from mrtm.catalogue import method
from mrtm.core.errors import MrtmError
from mrtm.ros.providers import RosServiceProvider, Watchdog
from mrtm.ros.services import offer, service_name

M = method("Directory", "people2office")
SLOW_S = 1.5


def handler(args, deadline):
    if args["personName"].startswith("slow"):
        time.sleep(SLOW_S)
    return {"office": "7412", "person": args["personName"]}


def main() -> None:
    rospy.init_node("provider_deadline", disable_signals=True)
    offer(M, service_name("behaviours", M), handler)
    rospy.wait_for_service(service_name("behaviours", M), timeout=10)
    watchdog = Watchdog()
    provider = RosServiceProvider("behaviours", watchdog)
    out = {}

    def call(name, deadline_s):
        t0 = time.monotonic()
        try:
            got = provider(M, {"personName": name}, time.time() + deadline_s)
        except MrtmError as exc:
            got = {"error": type(exc).__name__, "text": str(exc)}
        return dict(got, seconds=round(time.monotonic() - t0, 3))

    out["quick"] = call("Reid", 2.0)
    out["slow"] = call("slow Reid", 0.3)            # answers after 1.5 s: cut at 0.3 s
    out["after"] = call("Manuela", 2.0)             # a fresh connection, its own answer
    time.sleep(SLOW_S)                              # the late answer has come and gone
    out["again"] = call("Joydeep", 2.0)
    threads = [threading.Thread(target=lambda i=i: out.__setitem__(
        f"thread{i}", call("slow" if i == 0 else f"person{i}", 0.4 if i == 0 else 2.0)))
        for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    out["cut"] = watchdog.cut
    print(json.dumps(out), flush=True)
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
