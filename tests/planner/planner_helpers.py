"""Helpers for the planner tests: scenario dicts, and mrtm-plan run as a real process."""
from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path


ROOT = Path(__file__).resolve().parents[2]
MRTM_PLAN = Path(sys.executable).with_name("mrtm-plan")
PAPER_EXAMPLE = ROOT / "config" / "scenarios" / "paper_example.yaml"


@dataclass
class Run:
    """What one mrtm-plan process did."""
    status: int
    stdout: str
    stderr: str

    @property
    def json(self) -> dict:
        return json.loads(self.stdout)

    def row(self, topic: str) -> dict:
        return next(r for r in self.json["ranking"] if r["topic"] == topic)


def run_plan(path: Path | str, *args: str) -> Run:
    """Run the installed console script on a scenario file."""
    proc = subprocess.run([str(MRTM_PLAN), str(path), *args], capture_output=True,
                          text=True, timeout=30, cwd=ROOT)
    return Run(proc.returncode, proc.stdout, proc.stderr)


def base_scenario() -> dict:
    """One floor; cobot1 at O (0, 0); A is 5 m away, B 10 m, C 1 m, D 5 m (other side)."""
    return {
        "robot": "cobot1",
        "location": "O",
        "topics": [],
        "participants": [],
        "contents": [],
        "locations": [
            {"id": "O", "floor": 1, "x": 0.0, "y": 0.0},
            {"id": "A", "floor": 1, "x": 3.0, "y": 4.0},
            {"id": "B", "floor": 1, "x": 6.0, "y": 8.0},
            {"id": "C", "floor": 1, "x": 0.0, "y": 1.0},
            {"id": "D", "floor": 1, "x": -3.0, "y": -4.0},
        ],
        "other_robots": [],
    }


def items(topic: str, where: str, intros: int, details: int = 0, prefix: str = "") -> list:
    """Content items of one topic at one location: ids <prefix or topic>-i<n> / -d<n>."""
    tag = prefix or topic
    return ([{"id": f"{tag}-i{n}", "topic": topic, "level": "introduction",
              "location": where} for n in range(intros)]
            + [{"id": f"{tag}-d{n}", "topic": topic, "level": "details",
                "location": where} for n in range(details)])
