"""A CoBot as a ROS user meets it: started by ``roslaunch mrtm cobot.launch`` (which starts
a master when none runs), seen with a plain rospy client (services, tf, the move_base
action, /diagnostics), and driven by a real robot's navigation stack put in the simulated
base's place by remapping one name."""
import json
import subprocess
import sys
import time
from pathlib import Path

import lcm

from mrtm.launch import Roscore
from tests_support import tank_client

HELPERS = Path(__file__).resolve().parents[1] / "helpers"

#: A real robot's navigation stack, as small as it gets: it serves the action, prints each
#: goal and holds it until it is cancelled.
NAVIGATION_STACK = '''
import sys
import actionlib, rospy
from move_base_msgs.msg import MoveBaseAction, MoveBaseResult

rospy.init_node("real_navigation")

def execute(goal):
    p = goal.target_pose.pose.position
    print(f"GOAL {goal.target_pose.header.frame_id} {p.x:g} {p.y:g} {p.z:g}", flush=True)
    while not rospy.is_shutdown():
        if server.is_preempt_requested():
            print("CANCELLED", flush=True)
            server.set_preempted(MoveBaseResult(), "cancelled")
            return
        rospy.sleep(0.05)

server = actionlib.SimpleActionServer(sys.argv[1], MoveBaseAction, execute, auto_start=False)
server.start()
print("serving", sys.argv[1], flush=True)
rospy.spin()
'''


def _ros_user(core, *args, timeout=60):
    run = subprocess.run([sys.executable, HELPERS / "ros_user.py", *args], env=core.env,
                         capture_output=True, text=True, timeout=timeout)
    line = next((x for x in run.stdout.splitlines() if x.startswith("RESULT:")), None)
    assert run.returncode == 0 and line, run.stdout[-2000:] + run.stderr[-3000:]
    return json.loads(line[len("RESULT:"):])


def test_a_launched_cobot_in_a_plain_rospy_client(deployment, tmp_path):
    d = deployment
    core = Roscore(tmp_path / "master")         # not started: roslaunch starts the master
    launch = d.cobot("cobot1", core, time_scale=5.0)
    assert "auto-starting new master" in launch.output()
    got = _ros_user(core, "drive", "cobot1")
    for service in ("mrtm/Escort/escort", "mrtm/Speech/say", "behaviours/Navigation/goto",
                    "behaviours/visitor_arrived"):
        assert f"/cobot1/{service}" in got["services"]
    assert got["start"] == [0.0, 0.0, 0.0]                       # Elevator-1, floor 1
    assert got["arrived"]["state"] == 3 and got["arrived"]["at"] == [8.0, 0.0, 0.0]
    stop = got["cancelled"]
    assert stop["state"] == 2, stop                              # PREEMPTED
    assert 0.0 < stop["at"][2] < 8.0, stop                       # stopped in the elevator
    assert stop["later"] == stop["at"] and stop["feedback"] > 0
    assert _ros_user(core, "diagnostics", "cobot1", "OK", "10")["level"] == 0

    bus = lcm.LCM(d.team_bus)                    # forged and garbage team-bus messages
    for payload in (b"garbage", b"\x00" * 40, b"not signed at all" * 3):
        for channel in ("MRTM_ANNOUNCE", "MRTM_REQ.cobot1.Escort.escort"):
            bus.publish(channel, payload)
    warn = _ros_user(core, "diagnostics", "cobot1", "WARN", "10")
    assert warn["level"] == 1 and int(warn["values"]["dropped.unsigned"]) >= 6, warn
    assert "dropped in the last 10 s" in warn["message"]
    assert warn["others"]["cobot1 mrtm: registry"] == 0


def test_a_real_robots_navigation_stack_gets_the_goal_of_an_escort_booked_from_tank(
        deployment):
    d = deployment
    stack = d.tmp / "navigation_stack.py"
    stack.write_text(NAVIGATION_STACK)
    nav = d.processes.start([sys.executable, stack, "/cobot1/nav/move_base"],
                            env={"ROS_MASTER_URI": d.roscore.uri,
                                 "ROS_HOME": d.roscore.env["ROS_HOME"]},
                            ready="serving", name="navigation-stack")
    launch = d.cobot("cobot1", sim=False, move_base="nav/move_base")
    assert "process[cobot1/base-" not in launch.output()         # no simulated base
    d.tank()
    d.watcher.wait_for({"cobot1", "tank"})
    transport, tank = tank_client(d)
    try:
        now = time.time()
        task = tank.call("Escort", "escort", {"room": "Office-7412", "start": now,
                                              "end": now + 3600})["taskId"]
        nav.wait_for_output("GOAL map 0 0 24", 15)     # Elevator-7: floor 7 at z = 24 m
        assert tank.call("Escort", "cancelTask", {"taskId": task}) == {"status": 0}
        nav.wait_for_output("CANCELLED", 10)
    finally:
        transport.close()
    assert task not in d.state("cobot1")["task_ids"]
