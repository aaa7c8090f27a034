import re
import threading
import time

import pytest
from hypothesis import given, settings, strategies as st

from mrtm.core.calls import (Claim, IdGenerator, PendingCalls, Reply, ReplyCache, Request,
                             resolve_method)
from mrtm.core.clock import ManualClock
from mrtm.core.errors import NoProvider, ProviderFailed, Timeout, UnknownInterface, UnknownMethod


def req(rid="tank-1-aa", deadline=100.0, **args):
    return Request(rid, "tank", "cobot1", "Escort", "escort", args or {"room": "Office-7412"},
                   deadline)


def test_request_and_reply_values():
    r = req()
    assert r.qualname == "Escort.escort" and r.deadline == 100.0
    with pytest.raises(TypeError):
        r.args["room"] = "x"
    ok = Reply.success(r, "cobot1", {"taskId": "cobot1:a-1"})
    assert ok.ok and ok.unwrap() == {"taskId": "cobot1:a-1"} and ok.id == r.id
    bad = Reply.failure(r, "cobot1", NoProvider("no robot available for Escort.escort"))
    assert not bad.ok and bad.status == 4
    with pytest.raises(NoProvider, match="no robot available"):
        bad.unwrap()
    crash = Reply.failure(r, "cobot1", KeyError("room"))
    assert crash.status == ProviderFailed.code and "KeyError" in crash.error
    assert hash(ok) == hash(Reply(r.id, "cobot1", 0, "", {}))
    with pytest.raises(TypeError):
        ok.result["taskId"] = "other"


def test_ids_are_unique_across_threads_and_generators():
    gen = IdGenerator("tank")
    out = []
    threads = [threading.Thread(target=lambda: out.extend(gen() for _ in range(500)))
               for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(out)) == 2000 and all(re.fullmatch(r"tank-\d+-[0-9a-f]{8}", i) for i in out)
    assert sorted(int(i.split("-")[1]) for i in out) == list(range(1, 2001))
    assert IdGenerator("desk", token="t0")() == "desk-1-t0"
    assert IdGenerator("tank")() != IdGenerator("tank")()     # a restarted caller


def test_claim_execute_in_progress_cached():
    cache = ReplyCache(max_size=1024, ttl_s=60.0)
    assert cache.claim("a", 0.0, 10.0) is Claim.EXECUTE
    assert cache.claim("a", 1.0, 10.0) is Claim.IN_PROGRESS
    reply = Reply("a", "cobot1", 0, "", {"taskId": "t"})
    cache.complete("a", reply, 2.0)
    assert cache.claim_reply("a", 3.0, 10.0) == (Claim.CACHED, reply)
    assert cache.claim_reply("b", 11.0, 10.0) == (Claim.EXPIRED, None)


def test_replies_live_for_ttl_then_tombstones_until_the_deadline():
    cache = ReplyCache(max_size=1024, ttl_s=5.0)           # replies dropped 5 to 6.25 s after completion
    cache.claim("short", 0.0, 1.0)
    cache.complete("short", Reply("short", "r"), 0.5)
    cache.claim("long", 0.0, 60.0)
    cache.complete("long", Reply("long", "r"), 0.5)
    cache.claim("open", 0.0)                                      # no deadline
    cache.complete("open", Reply("open", "r"), 0.5)
    assert cache.claim("short", 5.4, 1.0) is Claim.CACHED
    assert cache.claim("long", 5.4, 60.0) is Claim.CACHED
    assert cache.claim("short", 6.3, 1.0) is Claim.EXPIRED       # gone, and past deadline
    # the reply is dropped after the ttl, the id is still known until the deadline
    assert cache.claim_reply("long", 30.0, 60.0) == (Claim.ANSWERED, None)
    assert len(cache) == 0 and cache.tombstones == 1
    assert cache.claim("open", 30.0) is Claim.EXECUTE            # protected for ttl only
    assert cache.claim("long", 61.0, 60.0) is Claim.EXPIRED
    assert cache.claim("x", 61.5, 90.0) is Claim.EXECUTE and cache.tombstones == 0


def test_when_full_old_replies_make_room_but_running_requests_never_do():
    cache = ReplyCache(max_size=3, ttl_s=100.0)
    assert cache.claim("busy", 0.0, 50.0) is Claim.EXECUTE
    for rid in ("a", "b"):
        cache.claim(rid, 0.0, 50.0)
        cache.complete(rid, Reply(rid, "r"), 0.0)
    assert cache.claim("c", 1.0, 50.0) is Claim.EXECUTE       # the replies of a, b go
    assert len(cache) == 2
    assert cache.claim_reply("a", 2.0, 50.0) == (Claim.ANSWERED, None)   # never run twice
    assert cache.claim("d", 2.0, 50.0) is Claim.EXECUTE
    assert cache.claim("e", 2.0, 50.0) is Claim.REFUSED       # three running: no room
    assert cache.claim("busy", 7.0, 50.0) is Claim.IN_PROGRESS


def test_tombstone_bound_refuses_new_requests():
    cache = ReplyCache(max_size=10, ttl_s=1.0, max_tombstones=2)
    for rid in ("a", "b"):
        cache.claim(rid, 0.0, 100.0)
        cache.complete(rid, Reply(rid, "r"), 0.0)
    assert cache.claim("c", 2.0, 100.0) is Claim.REFUSED and cache.tombstones == 2
    assert cache.claim("a", 2.0, 100.0) is Claim.ANSWERED
    assert cache.claim("c", 102.0, 200.0) is Claim.EXECUTE    # the tombstones expired


def test_memory_stays_rate_times_ttl():
    cache = ReplyCache(max_size=4096, ttl_s=1.0)
    now = 0.0
    for n in range(5000):              # 1000 calls/s, deadlines 3 s ahead
        now = n / 1000.0
        assert cache.claim(f"id{n}", now, now + 3.0) is Claim.EXECUTE
        cache.complete(f"id{n}", b"reply", now)
        assert len(cache) <= 1251 and cache.tombstones <= 4001
    assert cache.claim("id4900", now, 7.9) is Claim.CACHED      # within the ttl
    assert cache.claim("id3000", now, 6.0) is Claim.ANSWERED    # before its deadline
    cache.sweep(100.0)
    assert len(cache) == 0 and cache.tombstones == 0            # idle: everything goes


def test_a_refused_request_is_not_registered():
    cache = ReplyCache(max_size=1, ttl_s=60.0)
    assert cache.claim("other", 0.0, 50.0) is Claim.EXECUTE
    assert cache.claim("a", 0.0, 50.0) is Claim.REFUSED
    cache.complete("other", Reply("other", "r"), 1.0)
    assert cache.claim("a", 1.0, 50.0) is Claim.EXECUTE       # room again: it was never run


def test_the_claim_is_atomic_across_threads():
    cache, claims = ReplyCache(max_size=1024, ttl_s=60.0), []
    gate = threading.Barrier(8)

    def claim():
        gate.wait(5.0)
        claims.extend(cache.claim("a", 0.0, 10.0) for _ in range(50))

    threads = [threading.Thread(target=claim) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert claims.count(Claim.EXECUTE) == 1 and claims.count(Claim.IN_PROGRESS) == 399


@settings(max_examples=200)
@given(st.lists(st.tuples(st.integers(0, 15), st.floats(0, 3), st.booleans()), max_size=80),
       st.integers(1, 8))
def test_property_no_id_executed_twice(events, size):
    """Random repeats, delays and completions: every id runs at most once."""
    cache = ReplyCache(max_size=size, ttl_s=2.0)
    executed, in_progress, now = [], [], 0.0
    for n, dt, finish in events:
        now += dt
        rid = f"id{n}"
        if cache.claim(rid, now, deadline=n + 4.0) is Claim.EXECUTE:
            executed.append(rid)
            in_progress.append(rid)
        if finish and in_progress:
            done = in_progress.pop(0)
            cache.complete(done, Reply(done, "r"), now)
    assert len(executed) == len(set(executed))


def test_pending_resolve_then_wait():
    pending = PendingCalls()
    pending.add("a", time.time() + 5.0, robot="cobot1")
    assert not pending.resolve(Reply("a", "cobot2"))      # from another robot: ignored
    assert pending.resolve(Reply("a", "cobot1", 0, "", {"office": "Office-7412"}))
    assert not pending.resolve(Reply("a", "cobot1"))      # duplicate
    assert pending.wait("a").result["office"] == "Office-7412"
    assert len(pending) == 0 and not pending.resolve(Reply("a", "cobot1"))   # late
    with pytest.raises(KeyError):
        pending.wait("a")
    with pytest.raises(ValueError):
        pending.add("b", 1.0)
        pending.add("b", 1.0)


def test_pending_wait_times_out_at_the_deadline_with_a_manual_clock():
    clock = ManualClock(100.0)
    pending = PendingCalls(clock)
    pending.add("a", 102.0, robot="cobot1")
    with pytest.raises(Timeout, match="cobot1"):
        pending.wait("a")
    assert clock.now() == 102.0 and len(pending) == 0


def test_pending_reply_from_a_receive_thread_wakes_the_waiter():
    deadline_s = 10.0
    pending = PendingCalls()
    pending.add("a", time.time() + deadline_s)
    t = threading.Timer(0.02, lambda: pending.resolve(Reply("a", "cobot1")))
    t.start()
    t0 = time.monotonic()
    assert pending.wait("a").robot == "cobot1"
    # woken by the reply, not by the deadline (half of it is far above any scheduling delay)
    assert time.monotonic() - t0 < deadline_s / 2
    t.join()


def test_pending_many_concurrent_callers():
    pending = PendingCalls()
    ids = [f"c{i}" for i in range(50)]
    for rid in ids:
        pending.add(rid, time.time() + 5.0)
    results = {}
    waiters = [threading.Thread(target=lambda r=rid: results.__setitem__(r, pending.wait(r)))
               for rid in ids]
    for w in waiters:
        w.start()
    for rid in reversed(ids):
        pending.resolve(Reply(rid, "cobot1", 0, "", {"echo": rid}))
    for w in waiters:
        w.join()
    assert all(results[r].result["echo"] == r for r in ids)


def test_pending_cancel_wakes_the_waiter_with_a_timeout():
    pending = PendingCalls()
    pending.add("a", time.time() + 10.0)
    threading.Timer(0.02, lambda: pending.cancel("a")).start()
    t0 = time.monotonic()
    with pytest.raises(Timeout, match="no reply to a before the deadline$"):
        pending.wait("a")
    assert time.monotonic() - t0 < 5.0                  # woken, not timed out
    assert len(pending) == 0 and not pending.resolve(Reply("a", "x"))
    pending.cancel("a")                                  # twice: nothing left to cancel


def test_resolve_method_names_what_is_unknown():
    assert resolve_method("Escort", "escort").qualname == "Escort.escort"
    with pytest.raises(UnknownInterface, match="unknown interface 'Teleport'"):
        resolve_method("Teleport", "beam")
    with pytest.raises(UnknownMethod, match="interface Speech has no method 'shout'"):
        resolve_method("Speech", "shout")


def test_an_evicted_reply_without_deadline_still_never_runs_twice():
    cache = ReplyCache(max_size=2, ttl_s=60.0)
    for rid in ("a", "b"):
        assert cache.claim(rid, 0.0) is Claim.EXECUTE
        cache.complete(rid, Reply(rid, "r"), 0.0)
    assert cache.claim("c", 1.0) is Claim.EXECUTE          # evicts the replies of a, b
    assert cache.claim("a", 3.0) is Claim.ANSWERED
    assert cache.claim("a", 62.0) is Claim.EXECUTE         # protected for the ttl only


def test_an_executed_request_without_a_reply_to_keep():
    cache = ReplyCache(max_size=1024, ttl_s=1.0)
    cache.claim("a", 0.0, 10.0)
    cache.complete("a", None, 0.5)
    assert cache.claim_reply("a", 0.6, 10.0) == (Claim.ANSWERED, None)


def test_tombstones_are_capped_for_far_deadlines():
    from mrtm.core.calls import TOMBSTONE_MAX_S
    cache = ReplyCache(max_size=1024, ttl_s=1.0)
    cache.claim("a", 0.0, 1e12)
    cache.complete("a", Reply("a", "r"), 0.0)
    assert cache.claim("a", TOMBSTONE_MAX_S - 10, 1e12) is Claim.ANSWERED
    cache.sweep(TOMBSTONE_MAX_S + 2)
    assert cache.tombstones == 0


@pytest.mark.parametrize("size, ttl", [(0, 1.0), (1, 0.0), (-1, -1.0)])
def test_a_cache_needs_room_and_a_lifetime(size, ttl):
    with pytest.raises(ValueError, match="reply cache needs max_size >= 1 and ttl_s > 0"):
        ReplyCache(max_size=size, ttl_s=ttl)


def test_tombstones_are_bounded_by_64_per_entry_by_default():
    assert ReplyCache(max_size=3, ttl_s=1.0).max_tombstones == 192


def test_a_reply_lives_its_ttl_and_up_to_a_quarter_more():
    cache = ReplyCache(max_size=8, ttl_s=4.0)       # buckets of 1 s
    cache.claim("late", 0.0, 100.0)
    cache.complete("late", "r1", 0.99)                # the end of the first bucket
    assert cache.claim_reply("late", 4.98, 100.0) == (Claim.CACHED, "r1")
    assert cache.claim("late", 5.0, 100.0) is Claim.ANSWERED   # 0.99 + 4 s, its bucket gone


def test_a_bucket_ending_at_the_sweep_goes_with_it():
    cache = ReplyCache(max_size=8, ttl_s=1.0)
    cache.claim("a", 0.0, 10.5)                       # tombstone bucket [10, 11)
    cache.complete("a", None, 0.0)
    cache.sweep(10.99)
    assert cache.tombstones == 1
    cache.sweep(11.0)
    assert cache.tombstones == 0


def test_a_request_completed_at_its_deadline_leaves_no_tombstone():
    cache = ReplyCache(max_size=8, ttl_s=1.0)
    cache.claim("a", 0.0, 5.0)
    cache.complete("a", None, 5.0)
    assert cache.tombstones == 0


def test_completing_an_unclaimed_request_keeps_its_reply():
    cache = ReplyCache(max_size=8, ttl_s=1.0)
    cache.complete("x", "reply", 1.0)
    assert cache.claim_reply("x", 1.5, 9.0) == (Claim.CACHED, "reply")


def test_pending_errors_name_the_call():
    pending = PendingCalls()
    pending.add("b", 1.0)
    with pytest.raises(ValueError, match="call b is already pending"):
        pending.add("b", 1.0)
    with pytest.raises(KeyError, match="no pending call zz"):
        pending.wait("zz")


def test_a_reply_inside_the_last_second_is_still_waited_for():
    clock = ManualClock(100.0)
    pending = PendingCalls(clock)
    pending.add("a", 100.5)
    clock.call_at(100.2, lambda: pending.resolve(Reply("a", "cobot1")))
    assert pending.wait("a").robot == "cobot1" and clock.now() == pytest.approx(100.2)
