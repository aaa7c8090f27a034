"""`rostest mrtm cobot.test`, as a ROS user runs it: a CoBot launched with its own master
and a test node checking its services, move_base, tf and /diagnostics
(tests/rostest/)."""
import os
import subprocess
import xml.etree.ElementTree as ET


def test_rostest_mrtm_cobot_test_passes(tmp_path, isolated):
    home = tmp_path / "ros_home"
    env = dict(os.environ, ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"))
    env.pop("ROS_MASTER_URI", None)                 # rostest starts its own master
    run = subprocess.run(["rostest", "mrtm", "cobot.test"], env=env, capture_output=True,
                         text=True, timeout=240, cwd=tmp_path)
    assert run.returncode == 0 and "RESULT: SUCCESS" in run.stdout, \
        run.stdout[-4000:] + run.stderr[-2000:]
    suite = ET.parse(home / "test_results" / "mrtm" / "rosunit-cobot_interfaces.xml").getroot()
    cases = [c.get("name") for c in suite.iter("testcase")]
    assert len(cases) == 3 and suite.get("failures") == "0" and suite.get("errors") == "0", \
        ET.tostring(suite, encoding="unicode")[:3000]
