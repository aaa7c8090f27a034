<?xml version="1.0"?>
<package format="2">
  <name>mrtm</name>
  <version>0.1.0</version>
  <description>
    Multi-Robot Task Module: heterogeneous robot guides (ROS 1 CoBots, an LCM
    receptionist) that invoke each other's behaviours as if they were local and give
    visitors a personalised building tour.
  </description>
  <maintainer email="mrtm@example.invalid">mrtm developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>rosservice</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rdflib</exec_depend>
  <exec_depend>python3-cryptography</exec_depend>
  <!-- the desk's gettext catalogues are compiled with Babel's pybabel -->
  <build_depend>python3-babel</build_depend>

  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
