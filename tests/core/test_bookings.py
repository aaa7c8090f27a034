"""The bookings table on its own (mrtm.core.bookings): each state a booking goes through,
what is superseded and for how long, and what a sweep keeps. The keeper's tests drive it
through the bridge; these pin each answer of the table itself."""
from mrtm.core.bookings import (CANCELLED, DONE, GIVEN_UP, KEEP_S, UNDER_WAY, WAITING,
                                Bookings)

ESCORT = {"room": "Office-7412", "start": 100.0, "end": 900.0}


def _table():
    seen = []
    table = Bookings(on_change=seen.append)
    b = table.made("Escort.escort", ESCORT, "cobot1:a-1", "cobot1", 100.0, 900.0, now=50.0,
                   caller="desk")
    return table, b, seen


def test_a_booking_is_kept_under_its_first_task_and_found_by_any_of_its_tasks():
    table, b, seen = _table()
    assert (b.id, b.task, b.robot, b.state, b.caller, b.tasks) == \
        ("cobot1:a-1", "cobot1:a-1", "cobot1", UNDER_WAY, "desk", ("cobot1:a-1",))
    assert b.place == "Office-7412" and b.changed == 50.0 and seen == [b]
    assert table.get("cobot1:a-1") == b and table.get("nobody:x-1") is None
    moved = table.rebooked(b, "cobot2:b-1", "cobot2", now=60.0)
    assert (moved.task, moved.robot, moved.state, moved.tasks) == \
        ("cobot2:b-1", "cobot2", UNDER_WAY, ("cobot1:a-1", "cobot2:b-1"))
    assert moved.reason == "cobot1 was lost; re-booked on cobot2" and not moved.seen_allocated
    assert table.get("cobot2:b-1") == table.get("cobot1:a-1") == moved
    assert table.current_task("cobot1:a-1") == "cobot2:b-1"
    assert table.current_task("other:c-1") == "other:c-1"
    assert table.superseded(60.0) == ("cobot1:a-1",)        # the old task, not the current
    assert seen[-1] == moved and len(seen) == 2


def test_a_robot_is_done_with_a_booking_once_seen_allocated_then_free_again():
    table, b, _ = _table()
    table.robot_state("cobot1", available=True, now=60.0)   # free before it started: still on
    assert table.get(b.id).state == UNDER_WAY and not table.get(b.id).seen_allocated
    table.robot_state("cobot2", available=False, now=61.0)  # another robot: nothing
    assert not table.get(b.id).seen_allocated
    table.robot_state("cobot1", available=False, now=62.0)
    assert table.get(b.id).seen_allocated and table.get(b.id).state == UNDER_WAY
    table.robot_state("cobot1", available=False, now=63.0)
    assert table.get(b.id).changed == 62.0                  # no change: not set again
    table.robot_state("cobot1", available=True, now=64.0)
    done = table.get(b.id)
    assert (done.state, done.reason, done.changed) == (DONE, "cobot1 is free again", 64.0)
    table.robot_state("cobot1", available=False, now=65.0)  # done stays done
    assert table.get(b.id).state == DONE


def test_cancelled_says_whether_its_robot_was_told():
    table, b, _ = _table()
    table.cancelled(b.task, now=70.0)
    got = table.get(b.id)
    assert (got.state, got.reason, got.unreached) == (CANCELLED, "cancelled by the caller",
                                                       False)
    assert table.superseded(70.0) == ()
    other, c, _ = _table()
    other.cancelled(c.task, now=70.0, reached=False)
    got = other.get(c.id)
    assert got.reason == "cancelled by the caller; its robot was not reachable" and \
        got.unreached
    assert other.superseded(70.0) == ("cobot1:a-1",)        # its robot, back, drops it
    assert other.superseded(70.0 + KEEP_S - 1) == ("cobot1:a-1",)
    assert other.superseded(70.0 + KEEP_S) == ()


def test_orphans_are_the_bookings_of_robots_gone_and_those_waiting_until_the_window_ends():
    table, b, _ = _table()
    assert table.orphans(lambda robot: True, now=200.0) == []
    (orphan,) = table.orphans(lambda robot: robot != "cobot1", now=200.0)
    assert orphan.id == b.id
    waiting = table.waiting(orphan, "no robot available for Escort.escort", now=201.0)
    assert (waiting.state, waiting.reason) == (WAITING, "no robot available for Escort.escort")
    assert table.waiting(waiting, waiting.reason, now=202.0) is waiting    # no change
    assert [o.id for o in table.orphans(lambda robot: True, now=300.0)] == [b.id]
    assert table.orphans(lambda robot: True, now=900.0) == []
    given_up = table.get(b.id)
    assert given_up.state == GIVEN_UP and given_up.reason == (
        "no robot was free before the window ended (no robot available for Escort.escort)")
    other, c, _ = _table()
    assert other.orphans(lambda robot: False, now=900.0) == []   # under way, window over
    assert (other.get(c.id).state, other.get(c.id).reason) == (DONE, "its window ended")


def test_a_sweep_drops_finished_bookings_after_their_keep_time_only():
    table, b, _ = _table()
    table.made("Navigation.goto", {"place": "Lab-1", "start": 100.0, "end": 900.0},
               "cobot2:b-1", "cobot2", 100.0, 900.0, now=50.0)
    table.rebooked(b, "cobot3:c-1", "cobot3", now=60.0)
    table.cancelled("cobot3:c-1", now=70.0)
    table.sweep(70.0 + KEEP_S)                               # kept its whole keep time
    assert table.get("cobot1:a-1") is not None
    table.sweep(70.0 + KEEP_S + 1)
    assert table.get("cobot1:a-1") is None and table.get("cobot3:c-1") is None
    assert [r.id for r in table.rows()] == ["cobot2:b-1"]    # under way: kept
    table.sweep(10 * KEEP_S)
    assert [r.id for r in table.rows(states=(UNDER_WAY,))] == ["cobot2:b-1"]
    assert table.get("cobot2:b-1").place == "Lab-1"


def test_rows_come_by_start_then_id_and_a_change_of_an_unknown_booking_is_none():
    table = Bookings()
    for task, start in (("cobot2:b-1", 200.0), ("cobot1:a-2", 100.0), ("cobot1:a-1", 100.0)):
        table.made("Escort.escort", ESCORT, task, task.split(":")[0], start, 900.0, now=1.0)
    assert [r.id for r in table.rows()] == ["cobot1:a-1", "cobot1:a-2", "cobot2:b-1"]
    assert table.rows(states=(WAITING,)) == []
    assert table._set("nobody:x-1", 2.0, state=DONE) is None


def test_a_listener_that_fails_never_stops_the_table():
    def broken(booking):
        raise RuntimeError("listener down")
    table = Bookings(on_change=broken)
    b = table.made("Escort.escort", ESCORT, "cobot1:a-1", "cobot1", 100.0, 900.0, now=1.0)
    table.cancelled(b.task, now=2.0)
    assert table.get(b.id).state == CANCELLED


# -- what the second mutation run left alive -------------------------------------------

def test_a_booking_made_without_a_caller_has_none():
    b = Bookings().made("Escort.escort", ESCORT, "cobot1:a-1", "cobot1", 100.0, 900.0, 1.0)
    assert b.caller == ""


def test_only_bookings_under_way_or_waiting_can_be_orphans_and_a_window_ending_is_stamped():
    table, b, _ = _table()
    table.cancelled(b.task, now=60.0)
    assert table.orphans(lambda robot: False, now=200.0) == []      # cancelled: not again
    assert table.get(b.id).changed == 60.0
    other, c, _ = _table()
    other.orphans(lambda robot: True, now=900.0)
    assert (other.get(c.id).state, other.get(c.id).changed) == (DONE, 900.0)


def test_a_rebooking_starts_unseen_though_the_old_robot_was_seen_allocated():
    table, b, _ = _table()
    table.robot_state("cobot1", available=False, now=55.0)
    assert table.get(b.id).seen_allocated
    moved = table.rebooked(table.get(b.id), "cobot2:b-1", "cobot2", now=60.0)
    assert moved.seen_allocated is False


def test_a_robots_state_reaches_its_bookings_past_others_and_leaves_finished_ones_alone():
    table = Bookings()
    table.made("Escort.escort", ESCORT, "cobot2:b-1", "cobot2", 100.0, 900.0, now=1.0)
    table.made("Escort.escort", ESCORT, "cobot1:a-1", "cobot1", 200.0, 900.0, now=1.0)
    table.robot_state("cobot1", available=False, now=2.0)   # the first row is cobot2's
    assert table.get("cobot1:a-1").seen_allocated
    table.robot_state("cobot1", available=True, now=3.0)
    assert table.get("cobot1:a-1").state == DONE
    table.robot_state("cobot1", available=True, now=4.0)    # done: not stamped again
    assert table.get("cobot1:a-1").changed == 3.0


def test_a_sweep_unindexes_every_task_of_a_booking_it_drops():
    table, b, _ = _table()
    table.rebooked(b, "cobot2:b-1", "cobot2", now=60.0)
    table.cancelled("cobot2:b-1", now=70.0)
    table.sweep(70.0 + KEEP_S + 1)
    assert table._by_task == {} and table.rows() == []


def test_waiting_for_the_reason_a_booking_already_gives_still_makes_it_wait():
    table, b, _ = _table()
    moved = table.rebooked(b, "cobot2:b-1", "cobot2", now=60.0)
    waiting = table.waiting(moved, moved.reason, now=61.0)       # under way, same reason
    assert (waiting.state, waiting.changed) == (WAITING, 61.0)
