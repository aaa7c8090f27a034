"""ROS node of a CoBot's simulated base: the stand-in for its motors, localisation and
navigation stack, with the interfaces a real one has.

ROS interface (names relative to the robot's namespace):
  action    move_base (move_base_msgs/MoveBaseAction, server): a goal is a place's pose in
            map (floor F at z = (F - 1) * the building's floor_height_m); a new goal preempts
            the one under way; cancel stops the robot where it is; feedback at 10 Hz
  topics    pose (geometry_msgs/PoseStamped, map), odom (nav_msgs/Odometry,
            <robot>/odom -> <robot>/base_link), both at ~rate
  tf        map -> <robot>/odom (static, identity: a simulator does not drift),
            <robot>/odom -> <robot>/base_link at ~rate
  params    ~robot        robot id and frame prefix (default: the namespace's last part)
            ~building     building YAML (default: the package's config/building.yaml)
            ~start_place  where the robot starts (default: Elevator-1)
            ~speed        m/s in simulated time (default 1.0)
            ~time_scale   simulated seconds per wall second (default 1.0; a demo's
                          MRTM_SIM_EPOCH / MRTM_TIME_SCALE environment wins)
            ~rate         Hz of pose, odom and tf (default 10)
"""
from __future__ import annotations

import math
import threading

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import Odometry

from mrtm.robot.building import START_PLACE
from mrtm.core.clock import shared_sim_clock
from mrtm.core.errors import UnknownPlace
from mrtm.robot.sim import Pose, SimRobot
from mrtm.ros import params
from mrtm.ros.frames import MAP_FRAME, base_frame, odom_frame, pose_stamped, yaw_quaternion

__all__ = ["SimulatedBase", "main"]

FEEDBACK_HZ = 10.0


class SimulatedBase:
    """Serves ``move_base`` over a ``SimRobot`` and publishes where it is."""

    def __init__(self, robot: str, sim: SimRobot):
        self.robot, self.sim = robot, sim
        self.building = sim.building
        self._yaw = 0.0
        self._last: tuple[float, float, float, float] | None = None   # x, y, yaw, wall t
        self._lock = threading.Lock()
        self.pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10)
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self.static_tf.sendTransform(self._transform(MAP_FRAME, odom_frame(robot), 0, 0, 0, 0,
                                                     rospy.Time.now()))
        self.server = actionlib.SimpleActionServer("move_base", MoveBaseAction,
                                                   execute_cb=self.execute, auto_start=False)
        self.server.start()

    # -- the action -------------------------------------------------------------------
    def execute(self, goal) -> None:
        p = goal.target_pose.pose.position
        frame = goal.target_pose.header.frame_id.lstrip("/") or MAP_FRAME
        try:
            if frame != MAP_FRAME:
                raise UnknownPlace(f"goals are poses in {MAP_FRAME}, not in {frame!r}")
            place = self.building.place_at(p.x, p.y, p.z).id
        except UnknownPlace as exc:
            rospy.logwarn("%s: goal refused: %s", self.robot, exc)
            self.server.set_aborted(MoveBaseResult(), str(exc))
            return
        rospy.loginfo("%s: going to %s", self.robot, place)
        self.sim.go_to(place)
        rate = rospy.Rate(FEEDBACK_HZ)
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested():
                stopped = self.sim.stop()
                self.publish()          # tf and pose where it stopped, before the result
                self.server.set_preempted(MoveBaseResult(), f"stopped near {stopped.place}")
                return
            pose = self.sim.pose()
            self.server.publish_feedback(MoveBaseFeedback(base_position=self._pose_msg(pose)))
            if not pose.moving:
                self.publish()
                self.server.set_succeeded(MoveBaseResult(), f"at {place}")
                return
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                break
        self.server.set_aborted(MoveBaseResult(), "shutting down")

    # -- where it is ------------------------------------------------------------------
    def _pose_msg(self, pose: Pose, stamp=None) -> PoseStamped:
        return pose_stamped(pose.x, pose.y, pose.z, self._yaw, MAP_FRAME, stamp)

    @staticmethod
    def _transform(parent, child, x, y, z, yaw, stamp) -> TransformStamped:
        t = TransformStamped()
        t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
        t.transform.translation.x, t.transform.translation.y = x, y
        t.transform.translation.z = z
        t.transform.rotation = yaw_quaternion(yaw)
        return t

    def publish(self) -> None:
        """pose, odom and tf, once."""
        with self._lock:
            self._publish()

    def _publish(self) -> None:
        now = rospy.Time.now()
        pose = self.sim.pose()
        wall = now.to_sec()
        speed = turn = 0.0
        if self._last is not None:
            x0, y0, yaw0, t0 = self._last
            step = math.hypot(pose.x - x0, pose.y - y0)
            if step > 1e-6:
                self._yaw = math.atan2(pose.y - y0, pose.x - x0)
            if wall > t0:
                speed = step / (wall - t0)
                turn = math.remainder(self._yaw - yaw0, math.tau) / (wall - t0)
        self._last = (pose.x, pose.y, self._yaw, wall)
        self.pose_pub.publish(self._pose_msg(pose, now))
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id = now, odom_frame(self.robot)
        odom.child_frame_id = base_frame(self.robot)
        odom.pose.pose = self._pose_msg(pose, now).pose
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = speed, turn
        self.odom_pub.publish(odom)
        self.tf.sendTransform(self._transform(odom_frame(self.robot), base_frame(self.robot),
                                              pose.x, pose.y, pose.z, self._yaw, now))


def main(argv=None) -> None:
    rospy.init_node("base")
    robot, building = params.robot_id(), params.building()
    clock = shared_sim_clock(float(rospy.get_param("~time_scale", 1.0)))
    sim = SimRobot(building, clock, rospy.get_param("~start_place", START_PLACE),
                   float(rospy.get_param("~speed", 1.0)))
    base = SimulatedBase(robot, sim)
    rospy.loginfo("%s simulated base up at %s, serving %s", robot, sim.pose().place,
                  rospy.resolve_name("move_base"))
    rate = rospy.Rate(float(rospy.get_param("~rate", 10.0)))
    while not rospy.is_shutdown():
        base.publish()
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
