"""A picture of the demo in RViz: ``roslaunch mrtm rviz.launch`` against a CoBot's master,
on a virtual screen (Xvfb, Mesa's software OpenGL), taken while its guide tours."""
from __future__ import annotations

import logging
import re
import subprocess
import time
from pathlib import Path

from mrtm.launch import ManagedProcess

__all__ = ["snapshot"]

log = logging.getLogger("mrtm.demo")
SIZE = (1600, 1000)


def _touring(world, robot: str) -> bool:
    s = world.latest.get(robot)
    return bool(s and s.topic and s.group and s.next_location)


def snapshot(world, path: Path, robot: str = "cobot1", timeout: float = 90.0,
             settle_s: float = 12.0) -> bool:
    """Once ``robot``'s guide is on its way to a stop with its group, RViz on its master for
    ``settle_s`` seconds, then the screen to ``path`` (PNG); False when it could not be."""
    end = time.monotonic() + timeout
    while not _touring(world, robot):
        if time.monotonic() > end:
            log.warning("no RViz picture: %s never toured", robot)
            return False
        time.sleep(0.2)
    logs = world.out / "logs"
    xvfb = ManagedProcess(["Xvfb", "-displayfd", "1", "-screen", "0",
                           f"{SIZE[0]}x{SIZE[1]}x24", "-nolisten", "tcp"], logs / "xvfb.log")
    rviz = None
    try:
        xvfb.start()
        deadline = time.monotonic() + 10
        while not (m := re.search(r"^(\d+)$", xvfb.output(), re.M)):
            if time.monotonic() > deadline or not xvfb.alive():
                raise RuntimeError(f"Xvfb did not start: {xvfb.output()[-500:]}")
            time.sleep(0.1)
        env = dict(world.cores[robot].env, DISPLAY=f":{m.group(1)}", LIBGL_ALWAYS_SOFTWARE="1")
        rviz = ManagedProcess(["roslaunch", "--skip-log-check", "mrtm", "rviz.launch",
                               f"robot:={robot}"], logs / "rviz.log", env=env).start()
        time.sleep(settle_s)
        path.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(["import", "-window", "root", str(path)], env=env, check=True,
                       timeout=30, capture_output=True)
        log.info("RViz picture of %s: %s", robot, path)
        return True
    except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
        log.warning("no RViz picture: %s", exc)
        return False
    finally:
        if rviz is not None:
            rviz.stop()
        xvfb.stop()
