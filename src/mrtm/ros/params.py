"""The private parameters every CoBot node reads alike."""
from __future__ import annotations

import rospy

from mrtm.paths import config_path
from mrtm.robot.building import Building

__all__ = ["robot_id", "building"]


def robot_id() -> str:
    """``~robot``, by default the last part of the node's namespace."""
    default = rospy.get_namespace().strip("/").split("/")[-1] or "cobot"
    return rospy.get_param("~robot", default)


def building() -> Building:
    """The building of ``~building`` (default: the package's config/building.yaml)."""
    return Building.from_yaml(rospy.get_param("~building", str(config_path("building.yaml"))))
