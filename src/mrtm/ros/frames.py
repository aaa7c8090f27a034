"""Frames and poses of a CoBot in ROS (REP 105): ``map`` holds the building, every floor at
its own height (``Building.z_of``); ``<robot>/odom`` and ``<robot>/base_link`` are the
robot's own frames."""
from __future__ import annotations

import math

import rospy
from geometry_msgs.msg import PoseStamped, Quaternion

__all__ = ["MAP_FRAME", "odom_frame", "base_frame", "pose_stamped", "yaw_quaternion"]

MAP_FRAME = "map"


def odom_frame(robot: str) -> str:
    return f"{robot}/odom"


def base_frame(robot: str) -> str:
    return f"{robot}/base_link"


def yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def pose_stamped(x: float, y: float, z: float, yaw: float = 0.0, frame: str = MAP_FRAME,
                 stamp=None) -> PoseStamped:
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.header.stamp = stamp if stamp is not None else rospy.Time.now()
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = x, y, z
    msg.pose.orientation = yaw_quaternion(yaw)
    return msg
