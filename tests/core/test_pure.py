"""What each room may not import, checked on every module of it in a fresh interpreter:

* the pure rooms (core, the simulated robot, semantic concepts, the knowledge base, the
  planner, the exchange, the tour guide, the transport-neutral MRTM) neither ROS, LCM nor
  Zenoh, nor the edges that wrap them;
* the transport room (``mrtm.teambus``: moving bytes) nothing of the domain, the wire or
  security: it sits below them;
* the security room nothing of the wire or the domain above it.
"""
import pkgutil
import subprocess
import sys

import pytest

import mrtm

EDGES = ("rospy", "roslib", "genpy", "lcm", "zenoh", "mrtm.ros", "mrtm.lcmbus",
         "mrtm.zenohbus")
DOMAIN = ("mrtm.catalogue", "mrtm.collab", "mrtm.kb", "mrtm.planner", "mrtm.tour",
          "mrtm.bridge", "mrtm.semantic", "mrtm.desk", "mrtm.interface", "mrtm.core.registry",
          "mrtm.core.calls", "mrtm.core.locator", "mrtm.core.bookings", "mrtm.core.scheduler")
ROOMS = {
    "core": EDGES, "robot": EDGES, "semantic": EDGES, "kb": EDGES, "planner": EDGES,
    "collab": EDGES, "tour": EDGES, "bridge": EDGES,
    "teambus": EDGES + DOMAIN + ("mrtm.wire", "mrtm.security"),
    "security": EDGES + DOMAIN + ("mrtm.wire",),
}


def _modules(room: str) -> list[str]:
    package = __import__(f"mrtm.{room}", fromlist=["_"])
    return [f"mrtm.{room}"] + [m.name for m in pkgutil.walk_packages(package.__path__,
                                                                      f"mrtm.{room}.")]


def _imports(module: str) -> set[str]:
    code = (f"import sys\nimport {module}\n"
            "print('\\n'.join(sorted(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    return set(out.split())


@pytest.mark.parametrize("room", sorted(ROOMS))
def test_a_room_imports_nothing_it_may_not(room):
    bad = {}
    for module in _modules(room):
        found = sorted(m for m in _imports(module)
                       if any(m == f or m.startswith(f + ".") for f in ROOMS[room]))
        if found:
            bad[module] = found
    assert bad == {}


def test_every_room_of_the_package_is_known():
    rooms = {m.name for m in pkgutil.iter_modules(mrtm.__path__) if m.ispkg}
    assert set(ROOMS) <= rooms and {"wire", "security", "teambus"} <= rooms
