"""RosServiceProvider against a real roscore and service: a call in the caller's thread
that the watchdog cuts at its deadline, and the thread's next call on a fresh connection."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

HELPER = Path(__file__).resolve().parents[1] / "helpers" / "ros_provider_deadline.py"


def test_a_call_past_its_deadline_is_a_timeout_and_the_next_one_is_answered(roscore):
    run = subprocess.run([sys.executable, str(HELPER)], env=roscore.env, capture_output=True,
                         text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["quick"]["person"] == "Reid" and out["quick"]["office"] == "7412"
    assert out["slow"]["error"] == "Timeout"
    assert "did not answer before the deadline" in out["slow"]["text"]
    assert 0.25 <= out["slow"]["seconds"] < 1.0            # at its deadline, not the answer
    # the late answer of the cut call never reaches a later one
    assert out["after"]["person"] == "Manuela" and out["again"]["person"] == "Joydeep"
    assert out["thread0"]["error"] == "Timeout"
    assert [out[f"thread{i}"]["person"] for i in (1, 2)] == ["person1", "person2"]
    assert out["cut"] == 2
