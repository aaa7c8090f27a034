"""Run a module as __main__ in a process where importing any ROS package fails.

Usage: python tests/helpers/no_ros.py MODULE [ARGS...]; proves the module's process
never touches ROS (an import of rospy & co. raises and the process dies)."""
import importlib.abc
import runpy
import sys

FORBIDDEN = {"rospy", "rosgraph", "roslib", "genpy", "rostopic", "rosservice", "roslaunch"}


class NoRos(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in FORBIDDEN or name in ("mrtm.srv", "mrtm.msg"):
            raise ImportError(f"{name} imported in a process that must not use ROS")
        return None


sys.meta_path.insert(0, NoRos())
module = sys.argv[1]
sys.argv = sys.argv[1:]
runpy.run_module(module, run_name="__main__", alter_sys=True)
