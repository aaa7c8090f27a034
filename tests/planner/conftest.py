"""Fixtures for the planner tests."""
from __future__ import annotations

import pytest
import yaml

from planner_helpers import Run, run_plan


@pytest.fixture
def plan_file(tmp_path):
    """``plan_file(data)`` writes a scenario dict (or raw text) and runs mrtm-plan on it."""
    counter = iter(range(10**6))

    def run(data, *args: str) -> Run:
        path = tmp_path / f"scenario-{next(counter)}.yaml"
        path.write_text(data if isinstance(data, str) else yaml.safe_dump(data),
                        encoding="utf-8")
        return run_plan(path, *args)

    return run
