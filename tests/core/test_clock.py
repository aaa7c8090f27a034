import threading

import pytest

from mrtm.core.clock import ManualClock, ScaledClock, WallClock


def test_scaled_clock_runs_scale_times_faster():
    real = [100.0]
    clock = ScaledClock(scale=10.0, start=5000.0, real=lambda: real[0])
    assert clock.now() == 5000.0
    real[0] += 2.0
    assert clock.now() == pytest.approx(5020.0)
    with pytest.raises(ValueError):
        ScaledClock(scale=0)


def test_scaled_clock_wait_takes_scaled_real_time():
    clock = ScaledClock(scale=100.0)
    ev = threading.Event()
    t0 = clock.now()
    assert clock.wait(ev, 5.0) is False          # 5 simulated s = 0.05 real s
    assert clock.now() - t0 == pytest.approx(5.0, abs=3.0)


def test_manual_clock_runs_actions_in_order_and_wait_advances():
    clock = ManualClock(10.0)
    seen = []
    ev = threading.Event()
    clock.call_at(15.0, lambda: seen.append(("b", clock.now())))
    clock.call_at(12.0, lambda: seen.append(("a", clock.now())))
    clock.call_at(20.0, ev.set)
    assert clock.wait(ev, 100.0) is True
    assert clock.now() == 20.0
    assert seen == [("a", 12.0), ("b", 15.0)]
    ev2 = threading.Event()
    assert clock.wait(ev2, 3.0) is False and clock.now() == 23.0
    clock.call_at(1.0, lambda: seen.append("past"))      # already due: runs at once
    assert seen[-1] == "past" and clock.now() == 23.0


def test_wall_clock():
    ev = threading.Event()
    ev.set()
    assert WallClock().wait(ev, 1.0) is True
