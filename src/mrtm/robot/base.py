"""What the behaviours need of a robot base: the seam between them and whatever moves it.

``SimRobot`` is one (the simulated base, in-process); ``mrtm.ros.navigation.ActionBase`` is
another, which sends each trip as a ``move_base`` action goal to whichever node serves it
(the simulated base node, or a real robot's navigation stack).
"""
from __future__ import annotations

from typing import Protocol

from mrtm.core.clock import Clock
from mrtm.robot.building import Building
from mrtm.robot.sim import Pose

__all__ = ["NavigationBase"]


class NavigationBase(Protocol):
    """A robot base in ``building``; ``clock`` is the time the behaviours wait in."""

    building: Building
    clock: Clock

    def travel(self, place: str) -> bool:
        """Go to ``place`` and block until there: True on arrival, False when stopped,
        replaced by another trip or refused."""

    def stop(self) -> object:
        """Stop where the robot is; a ``travel`` under way returns False."""

    def pose(self) -> Pose:
        """Where the robot is now."""
