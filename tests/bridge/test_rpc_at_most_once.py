"""At most once on the product's own dispatch (``RpcEndpoint._on_request``): copies of a
request (resends, duplicates) arriving while it runs, after its reply, after the reply gave
way to a tombstone and after its deadline never run the handler again, and each gets the
answer the protocol documents. Time on the serving side is a ManualClock, so the reply's
lifetime and the deadline pass when the test says, not when a loaded machine gets there.
Most tests ack at dispatch (``ack_delay=0``), so that each answer can be counted: a
delayed ack is sent by its own thread, whenever the scheduler runs it (its rule is tested
in test_rpc_acks.py)."""
import collections
import queue
import threading
import time

import pytest

from mrtm.bridge.rpc import ACK_DELAY_S, REPLY_TTL_S, RpcEndpoint
from mrtm.core.calls import Reply, Request
from mrtm.core.clock import ManualClock
from mrtm.core.errors import Busy, ProviderFailed
from mrtm.teambus import MemoryBus, channels
from mrtm.wire import codec

PREFIX = channels.TEAM_PREFIX
CHANNEL = channels.request(PREFIX, "cobot1", "Directory", "people2office")
FP = codec.wire_fingerprints()["Directory.people2office"]
WAIT_S = 10.0          # how long a test waits for something that must happen (never reached)


class Served:
    """A serving endpoint on a memory bus, a handler that counts its runs per request id
    and holds the ones named ``slow`` until released, and what came back to 'tank'."""

    def __init__(self, cache_size=None, ack_delay=0.0):
        # whole seconds: a deadline travels in microseconds (int(t * 1e6)), and t * 1e6 of
        # an arbitrary epoch float may round up past t, so a copy sent at "the deadline
        # itself" was, now and then, a fraction of a microsecond before it
        self.clock = ManualClock(float(int(time.time())))
        self.bus = MemoryBus()
        self.server_t, self.raw = self.bus.transport(), self.bus.transport()
        self.runs = collections.Counter()
        self.started = threading.Semaphore(0)
        self.release = threading.Event()
        self.server = RpcEndpoint(self.server_t, "cobot1", clock=self.clock,
                                  ack_delay=ack_delay)
        if cache_size is not None:      # a small cache, to reach "full" with few requests
            self.server.cache = type(self.server.cache)(max_size=cache_size, ttl_s=REPLY_TTL_S)
        self.server.serve(self._handler)
        self.heard = queue.Queue()
        self.raw.subscribe(rf"{PREFIX}(REP|ACK)\.tank(\..*)?",
                           lambda ch, data: self.heard.put((ch, data)))
        self._markers = 0

    def _handler(self, req):
        self.runs[req.id] += 1
        name = req.args["personName"]
        if name.startswith("slow"):
            self.started.release()
            assert self.release.wait(WAIT_S), "the test never released the handler"
        if name == "broken":
            raise RuntimeError("table corrupted")
        return Reply.success(req, "cobot1", {"office": f"office-of-{name}"})

    def request(self, rid, name="Ann", deadline_s=10.0, caller="tank"):
        req = Request(rid, caller, "cobot1", "Directory", "people2office",
                      {"personName": name}, self.clock.now() + deadline_s)
        return codec.encode_request(req, FP)

    def send(self, data, copies=1):
        for _ in range(copies):
            self.raw.publish(CHANNEL, data)

    def answers(self, *running):
        """Everything heard until a marker request sent now is answered: the server reads
        its channel in order and answers every copy before it reads the marker, so what
        the copies got has all arrived; a handler's reply comes when it returns, from a
        pool thread that may finish after the marker's: name each executed id in
        ``running``, once per reply awaited. [(kind, value, bytes)] without the marker's."""
        self._markers += 1
        rid = f"marker-{self._markers}"
        self.send(self.request(rid, "marker"))
        got, waiting, marked = [], collections.Counter(running), False
        while +waiting or not marked:
            ch, data = self.heard.get(timeout=WAIT_S)
            kind, value = codec.decode(data, ch)
            if value.id == rid:
                marked = marked or kind == "reply"
                continue
            if kind == "reply":
                waiting[value.id] -= 1
            got.append((kind, value, data))
        return got

    def close(self):
        self.release.set()
        self.server.close()
        self.server_t.close()
        self.raw.close()


@pytest.fixture
def served():
    s = Served()
    yield s
    s.close()


def _kinds(answers):
    return collections.Counter(kind for kind, _, _ in answers)


def _replies(answers):
    return [(value, raw) for kind, value, raw in answers if kind == "reply"]


def _dropped(s, reason):
    return s.server.counters.snapshot()["dropped"].get(reason, 0)


def test_copies_arriving_while_it_runs_are_acked_never_run():
    s = Served(ack_delay=ACK_DELAY_S)             # the product's ack timing
    try:
        data = s.request("tank-1", "slow")
        s.send(data)
        assert s.started.acquire(timeout=WAIT_S)
        s.send(data, copies=20)                              # resends while it runs
        while_running = s.answers()
        assert s.runs["tank-1"] == 1
        # every copy is acked at once (the first too, by the delayed ack, when it runs)
        assert {v.id for _, v, _ in while_running} == {"tank-1"}
        assert _kinds(while_running)["ack"] >= 20 and _kinds(while_running)["reply"] == 0
        s.release.set()
        done = _replies(s.answers("tank-1"))
        assert [v.result["office"] for v, _ in done] == ["office-of-slow"]
        assert s.runs["tank-1"] == 1
    finally:
        s.close()


def test_copies_dispatched_at_once_from_many_threads_run_once(served):
    """The claim is atomic: copies racing into the dispatch from several receive threads
    find the claim of whichever came first."""
    s = served
    data = s.request("tank-2", "slow")
    threads, each, gate = 8, 25, threading.Barrier(8)

    def dispatch():
        gate.wait(WAIT_S)
        for _ in range(each):
            s.server._on_request(CHANNEL, data)

    workers = [threading.Thread(target=dispatch) for _ in range(threads)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(WAIT_S)
    assert s.started.acquire(timeout=WAIT_S)
    s.release.set()
    got = s.answers("tank-2")
    assert s.runs["tank-2"] == 1
    # one ack as it started, one for each copy that found it running; one reply
    assert _kinds(got) == {"ack": threads * each, "reply": 1}


def test_copies_after_the_reply_get_the_same_reply(served):
    s = served
    data = s.request("tank-3", "Bo")
    s.send(data)
    [(first, raw)] = _replies(s.answers("tank-3"))
    assert first.result["office"] == "office-of-Bo"
    s.clock.advance(REPLY_TTL_S / 2)                        # within the reply's lifetime
    s.send(data, copies=5)
    again = s.answers()
    assert [kind for kind, _, _ in again] == ["reply"] * 5
    assert {r for _, _, r in again} == {raw}                # the kept bytes, resent
    assert s.runs["tank-3"] == 1


def test_copies_after_the_reply_was_dropped_are_acked_never_run(served):
    s = served
    data = s.request("tank-4", "Cy", deadline_s=10.0)
    s.send(data)
    assert _kinds(s.answers("tank-4")) == {"ack": 1, "reply": 1}
    s.clock.advance(REPLY_TTL_S * 1.25 + 0.01)             # the reply is gone, its tombstone left
    s.server.sweep()
    assert len(s.server.cache) == 0 and s.server.cache.tombstones >= 1
    s.send(data, copies=3)
    got = s.answers()
    # an ack tells the caller the call ran: it waits for its deadline, tries no one else
    assert _kinds(got) == {"ack": 3} and all(v.accepted for _, v, _ in got)
    assert _dropped(s, "answered") == 3 and s.runs["tank-4"] == 1
    s.clock.advance(5.0)                                    # still before the deadline
    s.send(data)
    assert _kinds(s.answers()) == {"ack": 1} and s.runs["tank-4"] == 1


def test_copies_after_the_deadline_are_dropped(served):
    s = served
    data = s.request("tank-5", "Di", deadline_s=3.0)
    s.send(data)
    assert _kinds(s.answers("tank-5")) == {"ack": 1, "reply": 1}
    s.clock.advance(3.0)                                    # the deadline itself
    s.send(data, copies=2)
    assert s.answers() == [] and _dropped(s, "expired") == 2
    s.clock.advance(100.0)
    s.server.sweep()                                        # replies and tombstones gone
    assert len(s.server.cache) == 0 and s.server.cache.tombstones == 0
    s.send(data)
    assert s.answers() == [] and s.runs["tank-5"] == 1


def test_a_request_first_seen_after_its_deadline_never_runs(served):
    s = served
    data = s.request("tank-6", "Ed", deadline_s=1.0)
    s.clock.advance(1.5)                                    # it spent its time on the way
    s.send(data)
    assert s.answers() == [] and s.runs["tank-6"] == 0 and _dropped(s, "expired") == 1


def test_a_failing_provider_is_run_once_and_its_failure_resent(served):
    s = served
    data = s.request("tank-7", "broken")
    s.send(data)
    [(first, raw)] = _replies(s.answers("tank-7"))
    assert first.status == ProviderFailed.code and "table corrupted" in first.error
    s.send(data, copies=2)
    assert [r for _, _, r in s.answers()] == [raw, raw]
    assert s.runs["tank-7"] == 1


def test_other_calls_with_the_same_id_are_other_requests(served):
    s = served
    s.send(s.request("tank-8", "Fay"))
    s.send(s.request("tank-8", "Gus"))                      # the id reused, other arguments
    s.send(s.request("tank-8", "Fay", caller="desk"))       # another caller's numbering
    first = s.answers("tank-8", "tank-8")                   # (desk's answers go to desk)
    assert sorted(v.result["office"] for v, _ in _replies(first)) == \
        ["office-of-Fay", "office-of-Gus"]
    s.send(s.request("tank-8", "Fay"))                      # a copy of the first
    assert [v.result["office"] for v, _ in _replies(s.answers())] == ["office-of-Fay"]
    assert s.runs["tank-8"] == 3


def test_a_full_cache_of_running_calls_answers_busy_and_runs_nothing_blind():
    s = Served(cache_size=2)
    try:
        s.send(s.request("tank-10", "slow-a"))
        s.send(s.request("tank-11", "slow-b"))
        assert s.started.acquire(timeout=WAIT_S) and s.started.acquire(timeout=WAIT_S)
        s.send(s.request("tank-12", "Ivy"))
        got = [(k, v) for k, v, _ in s.answers() if v.id == "tank-12"]
        assert [(k, v.status) for k, v in got] == [("reply", Busy.code)]
        assert s.runs["tank-12"] == 0
        s.release.set()
        assert len(_replies(s.answers("tank-10", "tank-11"))) == 2
        s.send(s.request("tank-12", "Ivy"))                 # room again: now it runs
        assert [v.result["office"] for v, _ in _replies(s.answers("tank-12"))] == \
            ["office-of-Ivy"]
    finally:
        s.close()
