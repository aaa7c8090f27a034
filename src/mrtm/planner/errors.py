"""Errors of the tour planner.

    PlannerError          the planner was handed objects it cannot plan with
     +-- ScenarioError    a scenario file is not valid (names the problem)
"""
from __future__ import annotations

from mrtm.core.errors import MrtmError


class PlannerError(MrtmError, ValueError):
    """The planner cannot work with what it was given (for example an unknown location)."""


class ScenarioError(PlannerError):
    """A scenario file is not valid; the message names the problem in one line."""
