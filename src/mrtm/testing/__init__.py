"""Test support, rostest-style: real roscore, real LCM buses, real node processes.

Used by ``tests/conftest.py``; importable by anyone testing nodes built on mrtm.
"""
from mrtm.testing.processes import ManagedProcess, free_port
from mrtm.testing.ros import Roscore, start_cobot, start_node, wait_for_service
from mrtm.testing.lcmbus import unique_lcm_url

__all__ = ["ManagedProcess", "free_port", "Roscore", "start_cobot", "start_node",
           "wait_for_service", "unique_lcm_url"]
