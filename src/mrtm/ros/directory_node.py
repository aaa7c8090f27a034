"""ROS node serving Directory.people2office from a YAML table.

ROS interface:
  service  behaviours/Directory/people2office  (mrtm/DirectoryPeople2office)
  param    ~table   path of the person -> office YAML (default: the package's
                    config/directory.yaml)
"""
from __future__ import annotations

import rospy

from mrtm.behaviours.directory import Directory
from mrtm.catalogue import bind
from mrtm.paths import config_path
from mrtm.ros.services import at_once, offer, service_name


def main(argv=None) -> None:
    rospy.init_node("directory")
    table = rospy.get_param("~table", str(config_path("directory.yaml")))
    directory = Directory.load(table)
    for m, handler in bind("Directory", directory).items():
        offer(m, service_name("behaviours", m), at_once(handler))
    rospy.loginfo("directory: %d people from %s", len(directory), table)
    rospy.spin()
