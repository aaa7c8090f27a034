"""The core and the simulated robot import neither rospy nor lcm."""
import subprocess
import sys

MODULES = ["mrtm.core.errors", "mrtm.core.clock", "mrtm.core.registry", "mrtm.core.locator",
           "mrtm.core.calls", "mrtm.core.scheduler", "mrtm.robot.building", "mrtm.robot.sim",
           "mrtm.robot.escort"]


def test_no_ros_no_lcm():
    code = ("import sys\n" + "".join(f"import {m}\n" for m in MODULES)
            + "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
              "('rospy', 'lcm', 'roslib', 'genpy'))\nprint(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ""
