"""Hop marks: off by default, written at exit when on, bounded; a call's marks cut into hops."""
from __future__ import annotations

import os
import subprocess
import sys

from mrtm.benchmarks import hops
from mrtm.core import trace

MARKING = """
from mrtm.core import trace
for i in range(3):
    trace.mark("app@TANK_", "call")
    trace.mark("mrtm@TANK_", "request in")
    trace.mark("app@TANK_", "done")
"""


def test_a_process_marks_only_when_told_and_writes_its_marks_at_exit(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != trace.ENV}
    subprocess.run([sys.executable, "-c", MARKING], env=env, check=True)
    assert not list(tmp_path.iterdir())
    subprocess.run([sys.executable, "-c", MARKING], env=dict(env, **{trace.ENV: str(tmp_path)}),
                   check=True)
    files = list(tmp_path.glob("*.trace"))
    assert len(files) == 1
    marks = trace.read(tmp_path)
    assert [(w, p) for _, w, p in marks][:3] == [("app@TANK_", "call"),
                                                 ("mrtm@TANK_", "request in"),
                                                 ("app@TANK_", "done")]
    assert len(marks) == 9 and [t for t, _, _ in marks] == sorted(t for t, _, _ in marks)


def test_marks_are_bounded_and_stop_when_stopped(tmp_path, monkeypatch):
    monkeypatch.setattr(trace, "MAX_MARKS", 5)
    trace.start(tmp_path)
    try:
        for _ in range(9):
            trace.mark("a", "b")
        trace.stop()
        trace.mark("a", "b")
        assert not trace.enabled()
        trace.start(tmp_path)
        path = trace.write()
    finally:
        trace.stop()
    assert len(path.read_text().splitlines()) == 5


def test_the_common_path_is_cut_into_named_steps_that_add_up_to_the_call():
    def call(t0, gaps, path=("sent", "request in")):
        marks, t = [(t0, "bench", "call")], t0
        for (where, point), gap in zip([("bench", path[0]), ("tank", path[1]),
                                        ("bench", "done")], gaps):
            t += gap
            marks.append((t, where, point))
        return marks
    marks = (call(0, [100_000, 50_000, 200_000]) + call(1_000_000, [100_000, 70_000, 200_000])
             + call(2_000_000, [100_000, 60_000, 220_000])
             + call(3_000_000, [1, 1, 1], path=("sent", "something else")))
    marks.append((3_500_000, "tank", "idle"))           # between calls: nobody's
    b = hops.breakdown(marks, "bench", {"bench": "app@TANK_", "tank": "mrtm@TANK_"})
    assert (b["calls"], b["on_the_common_path"]) == (4, 3)
    assert [s["step"] for s in b["steps"]] == [
        "app: encode and publish the request", "Tank's local bus (LCM), app to MRTM",
        "mrtm@TANK_ request in -> app@TANK_ done"]
    assert [s["ms"]["p50"] for s in b["steps"]] == [0.1, 0.06, 0.2]
    assert (b["call_ms"]["p50"], b["sum_of_step_p50_ms"]) == (0.37, 0.36)    # about the same
    assert hops.group(b["steps"], {"bus": ("bus",)}) == {"bus": 0.06, "other": 0.3}
