import re
import threading
import time
from datetime import datetime, timezone

import pytest
from hypothesis import given, strategies as st

from mrtm.core.errors import BadArguments, Busy, Overlap, UnknownTask
from mrtm.core.scheduler import Scheduler, task_robot, to_epoch


def test_book_returns_distinct_task_ids_of_this_robot():
    s = Scheduler("cobot1")
    a = s.book("escort", "Office-7412", 0.0, 10.0)
    b = s.book("goto", "Office-3001", 10.0, 20.0)          # touching windows are fine
    assert a.id != b.id and task_robot(a.id) == task_robot(b.id) == "cobot1"
    assert [t.id for t in s.tasks()] == [a.id, b.id]


def test_restarted_scheduler_does_not_reuse_ids():
    assert Scheduler("cobot1").book("tour", "Elevator-1", 0, 1).id != \
        Scheduler("cobot1").book("tour", "Elevator-1", 0, 1).id


def test_overlap_is_refused_naming_the_conflicting_task():
    s = Scheduler("cobot1")
    a = s.book("escort", "Office-7412", 100.0, 200.0)
    with pytest.raises(Overlap) as err:
        s.book("tour", "Elevator-1", 150.0, 250.0)
    assert err.value.conflict == a.id and a.id in str(err.value)
    assert isinstance(err.value, Busy)
    with pytest.raises(Overlap):
        s.book("goto", "Office-3001", 50.0, 300.0)         # containing it
    assert len(s.tasks()) == 1


def test_cancel_frees_and_unknown_task_is_an_error():
    s = Scheduler("cobot1")
    a = s.book("escort", "Office-7412", 100.0, 200.0)
    assert s.cancel(a.id) == 0
    s.book("escort", "Office-7001", 100.0, 200.0)
    with pytest.raises(UnknownTask):
        s.cancel(a.id)
    with pytest.raises(UnknownTask):
        s.get("cobot1:zz-9")


@pytest.mark.parametrize("args", [
    ("fly", "Office-7412", 0.0, 1.0),
    ("escort", "", 0.0, 1.0),
    ("escort", "Office-7412", 5.0, 5.0),
    ("escort", "Office-7412", 6.0, 5.0),
    ("escort", "Office-7412", "noon", 5.0),
])
def test_bad_bookings(args):
    with pytest.raises(BadArguments):
        Scheduler("cobot1").book(*args)


def test_a_window_already_over_is_refused_and_ended_tasks_do_not_block():
    s = Scheduler("cobot1")
    s.book("goto", "Office-7412", 0.0, 10.0)
    with pytest.raises(BadArguments):
        s.book("goto", "Office-7412", 0.0, 10.0, now=11.0)
    s.book("goto", "Office-3001", 5.0, 30.0, now=11.0)     # overlaps only a finished task
    assert s.prune(11.0) and len(s.tasks()) == 1


def test_datetimes_are_accepted():
    s = Scheduler("cobot1")
    start = datetime(2011, 12, 4, 12, 0, tzinfo=timezone.utc)
    t = s.book("escort", "Office-7412", start, datetime(2011, 12, 4, 12, 30))  # naive = UTC
    assert t.start == to_epoch(start) and t.end - t.start == 1800.0


def test_availability_and_current():
    s = Scheduler("cobot1")
    assert s.is_available(0.0) and s.current(0.0) is None
    t = s.book("escort", "Office-7412", 100.0, 200.0)
    assert not s.is_available(0.0)             # allocated: holds a booking still to come
    assert s.current(50.0) is None and s.current(150.0) == t
    assert s.upcoming(150.0) == [t]
    assert s.is_available(200.0)
    s.cancel(t.id)
    assert s.is_available(150.0)


def test_task_robot():
    assert task_robot("cobot1:ab12-3") == "cobot1"
    assert task_robot("nonsense") is None and task_robot(":x") is None
    assert task_robot("cobot1:") is None and task_robot("cobot1::3") is None
    # neither a robot id nor a boot holds a colon: two colons are no task id
    assert task_robot("cobot1:ab12:3") is None and task_robot("a:b:c") is None
    with pytest.raises(ValueError):
        Scheduler("bad:id")
    with pytest.raises(ValueError, match=r"^bad boot 'ab:12'$"):
        Scheduler("cobot1", boot="ab:12")
    assert task_robot(Scheduler("cobot1", boot="ab12").book("tour", "E", 0, 1).id) == "cobot1"


def test_concurrent_bookings_of_one_window_accept_exactly_one():
    s = Scheduler("cobot1")
    won, lost = [], []
    barrier = threading.Barrier(8)

    def book():
        barrier.wait()
        try:
            won.append(s.book("escort", "Office-7412", 0.0, 10.0))
        except Overlap:
            lost.append(1)

    threads = [threading.Thread(target=book) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(won) == 1 and len(lost) == 7


windows = st.tuples(st.integers(0, 100), st.integers(1, 30)).map(lambda w: (w[0], w[0] + w[1]))
ops = st.lists(st.one_of(st.tuples(st.just("book"), windows),
                         st.tuples(st.just("cancel"), st.integers(0, 20))), max_size=60)


@given(ops)
def test_property_no_two_accepted_bookings_overlap_and_cancel_frees(operations):
    s = Scheduler("cobot1")
    held = []
    for op, arg in operations:
        if op == "book":
            start, end = arg
            clash = any(t.overlaps(start, end) for t in held)
            try:
                held.append(s.book("goto", "Office-7412", start, end))
                assert not clash
            except Overlap:
                assert clash
        elif held:
            victim = held.pop(arg % len(held))
            assert s.cancel(victim.id) == 0
            again = s.book("goto", "Office-7412", victim.start, victim.end)   # freed
            s.cancel(again.id)
        tasks = s.tasks()
        assert sorted(t.id for t in tasks) == sorted(t.id for t in held)
        for a, b in zip(tasks, tasks[1:]):
            assert a.end <= b.start


def test_ids_name_the_robot_its_boot_and_a_count_from_one():
    s = Scheduler("cobot1")
    first, second = (s.book("goto", "Office-7412", t, t + 1).id for t in (0, 1))
    assert re.fullmatch(r"cobot1:[0-9a-f]{6}-1", first) and second == first[:-1] + "2"
    assert Scheduler("cobot2", boot="b00t").book("goto", "Office-7412", 0, 1).id == \
        "cobot2:b00t-1"


def test_a_booking_keeps_what_was_booked_and_finishing_frees_it():
    s = Scheduler("cobot1")
    t = s.book("escort", "Office-7412", 10, 20)
    assert (t.kind, t.place, t.start, t.end) == ("escort", "Office-7412", 10.0, 20.0)
    assert s.get(t.id) is t
    assert s.finish(t.id) == 0 and s.tasks() == []
    with pytest.raises(UnknownTask, match=f"^cobot1 has no task '{t.id}'$"):
        s.get(t.id)
    with pytest.raises(UnknownTask, match="^cobot1 has no task 'cobot1:x-1'$"):
        s.finish("cobot1:x-1")


def test_windows_are_half_open():
    s = Scheduler("cobot1")
    later = s.book("goto", "Office-7412", 10.0, 20.0)
    s.book("goto", "Office-3001", 0.0, 10.0)          # ends as the other starts
    s.book("goto", "Office-3001", 20.0, 30.0)         # starts as it ends
    assert not later.active(9.99) and later.active(10.0) and not later.active(20.0)
    assert later.overlaps(19.0, 21.0) and not later.overlaps(20.0, 21.0)


def test_a_window_ending_now_is_over_and_a_task_ending_now_blocks_nothing():
    s = Scheduler("cobot1")
    with pytest.raises(BadArguments, match="^time window is already over$"):
        s.book("goto", "Office-7412", 0.0, 10.0, now=10.0)
    s.book("goto", "Office-7412", 0.0, 10.0)
    s.book("goto", "Office-3001", 5.0, 15.0, now=10.0)   # the first ends at 10: no overlap
    assert s.prune(10.0) and [t.place for t in s.tasks()] == ["Office-3001"]


@pytest.mark.parametrize("args, message", [
    (("fly", "Office-7412", 0.0, 1.0), "unknown task kind 'fly'; one of escort, goto, tour"),
    (("escort", "", 0.0, 1.0), "a booking needs a place"),
    (("escort", "Office-7412", 6.0, 5.0), r"time window ends before it starts \(6.0 >= 5.0\)"),
    (("escort", "Office-7412", "noon", 5.0), "not a time: 'noon'"),
])
def test_bad_bookings_are_named(args, message):
    with pytest.raises(BadArguments, match=f"^{message}$"):
        Scheduler("cobot1").book(*args)


def test_a_bad_robot_id_is_named():
    with pytest.raises(ValueError, match="^bad robot id 'a:b'$"):
        Scheduler("a:b")


def test_a_naive_datetime_is_utc_whatever_the_machine_zone(monkeypatch):
    monkeypatch.setenv("TZ", "America/New_York")
    time.tzset()
    try:
        assert to_epoch(datetime(1970, 1, 2)) == 86400.0
        assert to_epoch(datetime(1970, 1, 2, tzinfo=timezone.utc)) == 86400.0
    finally:
        monkeypatch.undo()
        time.tzset()
