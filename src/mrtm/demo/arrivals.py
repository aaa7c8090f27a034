"""A demo visitor pressing a CoBot's screen: one rospy process per robot, started with the
day, tells the robot the visitor of an escort has arrived (``behaviours/visitor_arrived``)
as soon as it is asked, trying again every 0.1 s while the robot is not yet waiting.

A process a call (``rosservice call``) costs 1 to 2 real seconds under load, minutes of the
day's simulated time: this one connects once.

``python -m mrtm.demo.arrivals ROBOT`` (ROS_MASTER_URI: the robot's master) reads one task
id a line on stdin and answers ``ok TASK`` or ``failed TASK: REASON`` a line on stdout.
"""
from __future__ import annotations

import re
import sys
import time

#: How long a visitor keeps pressing before giving up (real seconds).
PATIENCE_S = 60.0
RETRY_S = 0.1
_TASK = re.compile(r"[A-Za-z0-9_.:-]{1,128}")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    robot = argv[0]
    import rospy

    from mrtm.srv import VisitorArrived

    rospy.init_node("demo_visitors", anonymous=True, disable_signals=True)
    name = f"/{robot}/behaviours/visitor_arrived"
    rospy.wait_for_service(name, timeout=30)
    proxy = rospy.ServiceProxy(name, VisitorArrived, persistent=True)
    print("ready", flush=True)
    for line in sys.stdin:
        task = line.strip()
        if not _TASK.fullmatch(task):
            print(f"failed {task[:40]!r}: not a task id", flush=True)
            continue
        end, reason = time.monotonic() + PATIENCE_S, "timed out"
        while time.monotonic() < end:
            try:
                res = proxy(task)
            except (rospy.ServiceException, OSError) as exc:
                reason = str(exc)
                proxy = rospy.ServiceProxy(name, VisitorArrived, persistent=True)
            else:
                if res.success:
                    reason = ""
                    break
                reason = res.error
            time.sleep(RETRY_S)
        print(f"ok {task}" if not reason else f"failed {task}: {reason}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
