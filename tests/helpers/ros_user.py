"""A plain rospy client, as a ROS user would write one, of a launched CoBot; prints JSON.

  ros_user.py drive ROBOT          services, tf map -> base_link, a move_base goal that
                                   arrives, one that is cancelled on the way
  ros_user.py diagnostics ROBOT LEVEL TIMEOUT
                                   the first /diagnostics team-bus status of LEVEL
                                   (OK, WARN, ERROR) within TIMEOUT seconds
"""
import json
import sys
import time

import actionlib
import rosservice
import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

FLOOR_HEIGHT = 4.0


def goal(x, y, floor):
    g = MoveBaseGoal()
    g.target_pose.header.frame_id = "map"
    g.target_pose.header.stamp = rospy.Time.now()
    p = g.target_pose.pose
    p.position.x, p.position.y, p.position.z = x, y, (floor - 1) * FLOOR_HEIGHT
    p.orientation.w = 1.0
    return g


def where(buffer, robot, at=None):
    """Where tf puts the robot: its latest transform, or the first one stamped at or after
    ``at`` (tf and the action's result travel on different topics: after a result, ask
    for a transform from then on)."""
    t = buffer.lookup_transform("map", f"{robot}/base_link", at or rospy.Time(0),
                                rospy.Duration(5.0)).transform.translation
    return [round(t.x, 3), round(t.y, 3), round(t.z, 3)]


def drive(robot):
    out = {"services": sorted(s for s in rosservice.get_service_list()
                              if s.startswith(f"/{robot}/"))}
    buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(buffer)
    out["start"] = where(buffer, robot)
    client = actionlib.SimpleActionClient(f"/{robot}/move_base", MoveBaseAction)
    assert client.wait_for_server(rospy.Duration(10)), "no move_base server"
    client.send_goal_and_wait(goal(8.0, 0.0, 1), rospy.Duration(30))      # Hall-1-1
    out["arrived"] = {"state": client.get_state(),
                      "at": where(buffer, robot, rospy.Time.now())}
    feedback = []
    client.send_goal(goal(8.0, 4.0, 3), feedback_cb=lambda f: feedback.append(
        f.base_position.pose.position.z))                                  # Office-3001
    end = time.monotonic() + 10
    while (not feedback or feedback[-1] <= 0.5) and time.monotonic() < end:
        time.sleep(0.05)                     # until it rides the elevator
    client.cancel_goal()
    client.wait_for_result(rospy.Duration(10))
    stopped = where(buffer, robot, rospy.Time.now())
    time.sleep(1.0)
    out["cancelled"] = {"state": client.get_state(), "at": stopped,
                        "later": where(buffer, robot), "feedback": len(feedback),
                        "text": client.get_goal_status_text()}
    return out


def diagnostics(robot, level, timeout):
    want = getattr(DiagnosticStatus, level)
    end = time.monotonic() + float(timeout)
    last = None
    while time.monotonic() < end:
        try:
            msg = rospy.wait_for_message("/diagnostics", DiagnosticArray, timeout=2.0)
        except rospy.ROSException:
            continue
        for s in msg.status:
            if s.name == f"{robot} mrtm: team bus":
                last = {"level": s.level, "message": s.message,
                        "values": {kv.key: kv.value for kv in s.values},
                        "others": {o.name: o.level for o in msg.status}}
                if s.level == want:
                    return last
    return {"timeout": True, "last": last}


def main():
    rospy.init_node("ros_user", anonymous=True, disable_signals=True)
    command, robot, *rest = sys.argv[1:]
    result = drive(robot) if command == "drive" else diagnostics(robot, *rest)
    print("RESULT:" + json.dumps(result), flush=True)


if __name__ == "__main__":
    main()
