"""A robot base reached through the ``move_base`` action: what the behaviours and the tour
guide drive on a CoBot.

Each trip is a ``move_base_msgs/MoveBaseAction`` goal: the place's pose in ``map`` (its
floor as z, ``Building.z_of``). Whoever serves the action moves the robot: the simulated
base (``mrtm.ros.base_node``) or a real robot's navigation stack, remapped onto the name.
Stopping cancels the goal. Where the robot is comes from a ``geometry_msgs/PoseStamped``
topic in ``map`` (the simulated base's ``pose``; remap it to a real robot's localisation).
"""
from __future__ import annotations

import logging
import threading
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

from mrtm.core.clock import Clock
from mrtm.robot.building import Building
from mrtm.robot.sim import Pose
from mrtm.ros.frames import MAP_FRAME, pose_stamped

__all__ = ["ActionBase"]

log = logging.getLogger(__name__)
#: Wall seconds after the pose last changed that the robot still counts as moving (it may
#: be driven by another client of the action, e.g. the tour guide).
STILL_AFTER_S = 0.5
_STATE_NAMES = {v: k for k, v in vars(GoalStatus).items() if k.isupper() and isinstance(v, int)}


class _Trip:
    def __init__(self, place: str):
        self.place = place
        self.done = threading.Event()
        self.state = GoalStatus.PENDING


class ActionBase:
    """``mrtm.robot.base.NavigationBase`` over an action client of ``action``. One trip at
    a time per instance; a new goal from any client preempts the one under way, whose
    ``travel`` then returns False."""

    def __init__(self, building: Building, clock: Clock, start_place: str,
                 action: str = "move_base", pose_topic: str = "pose",
                 server_timeout_s: float = 10.0):
        self.building = building
        self.clock = clock
        self.action = action
        self.server_timeout_s = server_timeout_s
        self._xyz = building.xyz(start_place)
        self._moved = -STILL_AFTER_S
        self._lock = threading.Lock()
        self._trip: _Trip | None = None
        self._client = actionlib.SimpleActionClient(action, MoveBaseAction)
        self._pose_sub = rospy.Subscriber(pose_topic, PoseStamped, self._on_pose, queue_size=1)

    def _on_pose(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        xyz = (p.x, p.y, p.z)
        if xyz != self._xyz:
            self._xyz, self._moved = xyz, time.monotonic()

    def pose(self) -> Pose:
        x, y, z = self._xyz
        near = self.building.nearest(x, y, z)
        with self._lock:
            moving = self._trip is not None and not self._trip.done.is_set()
        moving = moving or time.monotonic() - self._moved < STILL_AFTER_S
        return Pose(near.id, near.floor, x, y, moving, self.clock.now(), z)

    def wait_for_server(self, timeout_s: float) -> bool:
        """Until a node serves the action (False after ``timeout_s``)."""
        return self._client.wait_for_server(rospy.Duration(timeout_s))

    def travel(self, place: str) -> bool:
        goal = MoveBaseGoal(target_pose=pose_stamped(*self.building.xyz(place), frame=MAP_FRAME))
        if not self.wait_for_server(self.server_timeout_s):
            log.warning("no %s action server within %g s: not going to %s",
                        rospy.resolve_name(self.action), self.server_timeout_s, place)
            return False
        trip = _Trip(place)

        def done(state, result):
            trip.state = state
            trip.done.set()

        with self._lock:
            self._trip = trip
            self._client.send_goal(goal, done_cb=done)
        while not trip.done.wait(0.5):
            if rospy.is_shutdown():
                return False
        if trip.state != GoalStatus.SUCCEEDED:
            log.info("trip to %s ended %s: %s", place, _STATE_NAMES.get(trip.state, trip.state),
                     self._client.get_goal_status_text())
        return trip.state == GoalStatus.SUCCEEDED

    def stop(self) -> None:
        with self._lock:
            trip = self._trip
            if trip is not None and not trip.done.is_set():
                self._client.cancel_goal()
