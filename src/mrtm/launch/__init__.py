"""Starting the real parts, rostest-style: a roscore on a free port, ROS nodes and CoBots,
LCM bus URLs, network namespaces as hosts, processes in their own groups.

Used by the tests (``tests/conftest.py``) and the demo alike; importable by anyone testing
or running nodes built on mrtm.
"""
from mrtm.launch.processes import ManagedProcess, free_port
from mrtm.launch.ros import Roscore, start_cobot, start_node, wait_for_service
from mrtm.launch.lcmbus import unique_lcm_url

__all__ = ["ManagedProcess", "free_port", "Roscore", "start_cobot", "start_node",
           "wait_for_service", "unique_lcm_url"]
