"""The transport contract (mrtm.teambus.transport.Transport), passed by every transport:
memory, LCM, Zenoh. Each test runs on a pair of members of one bus."""
import threading
import time

import pytest

from mrtm.lcmbus.transport import LcmTransport
from mrtm.teambus import MemoryBus, channels
from mrtm.security.signing import MAX_ENVELOPE
from mrtm.teambus.transport import MAX_MESSAGE, BusError
from mrtm.launch import free_port, unique_lcm_url
from mrtm.zenohbus.transport import ZenohTransport


def _wait_linked(a, b, timeout=10.0):
    """Until a message from each reaches the other (Zenoh links come up in the background)."""
    heard = {"a": threading.Event(), "b": threading.Event()}
    a.subscribe("CONTRACT_PING_B", lambda ch, d: heard["a"].set())
    b.subscribe("CONTRACT_PING_A", lambda ch, d: heard["b"].set())
    end = time.monotonic() + timeout
    while time.monotonic() < end and not (heard["a"].is_set() and heard["b"].is_set()):
        a.publish("CONTRACT_PING_A", b"")
        b.publish("CONTRACT_PING_B", b"")
        time.sleep(0.05)
    assert heard["a"].is_set() and heard["b"].is_set(), "the two members never linked"


@pytest.fixture(params=["memory", "lcm", "zenoh"])
def pair(request, isolated):
    if request.param == "memory":
        bus = MemoryBus()
        a, b = bus.transport(), bus.transport()
    elif request.param == "lcm":
        url = unique_lcm_url()
        a, b = LcmTransport(url), LcmTransport(url)
    else:
        port = free_port()
        a = ZenohTransport(f"zenoh:?listen=tcp/127.0.0.1:{port}")
        b = ZenohTransport(f"zenoh:?connect=tcp/127.0.0.1:{port}")
        _wait_linked(a, b)
    yield a, b
    for t in (a, b):
        t.close()


class Inbox:
    def __init__(self):
        self.items = []
        self.cv = threading.Condition()

    def __call__(self, channel, data):
        with self.cv:
            self.items.append((channel, data))
            self.cv.notify_all()

    def wait(self, n, timeout=5.0):
        with self.cv:
            self.cv.wait_for(lambda: len(self.items) >= n, timeout)
            return list(self.items)


def test_everyone_matching_hears_it_the_sender_too(pair):
    a, b = pair
    at_a, at_b = Inbox(), Inbox()
    pattern = channels.replies_to(channels.TEAM_PREFIX, "tank")
    a.subscribe(pattern, at_a)
    b.subscribe(pattern, at_b)
    time.sleep(0.2)                  # a subscription hears what is published after it
    chan = channels.reply(channels.TEAM_PREFIX, "tank", "Escort", "escort")
    a.publish(chan, b"one")
    assert at_b.wait(1) == [(chan, b"one")]
    assert at_a.wait(1) == [(chan, b"one")]          # a sender hears itself


def test_patterns_match_whole_channel_names(pair):
    a, b = pair
    got = Inbox()
    b.subscribe(channels.exactly(channels.collab("cobot1")), got)
    b.subscribe(channels.ANNOUNCE, got)
    time.sleep(0.2)
    for chan in (channels.collab("cobot12"), "MRTM_ANNOUNCE_X", "XMRTM_ANNOUNCE",
                 channels.collab("cobot1"), channels.ANNOUNCE):
        a.publish(chan, chan.encode())
    time.sleep(0.5)
    assert sorted(c for c, _ in got.wait(2)) == sorted([channels.collab("cobot1"),
                                                         channels.ANNOUNCE])


def test_overlapping_subscriptions_each_get_it_and_counters_count_deliveries(pair):
    a, b = pair
    first, second = Inbox(), Inbox()
    b.subscribe(".*", first)
    b.subscribe(channels.exactly(channels.PROBE), second)
    time.sleep(0.2)
    before = b.counters.snapshot()["received"].get("messages", 0)
    sent_before = a.counters.snapshot()["sent"].get("messages", 0)
    a.publish(channels.PROBE, b"x" * 10)
    first.wait(1)
    second.wait(1)
    time.sleep(0.2)
    assert [c for c, _ in first.items if c == channels.PROBE] == [channels.PROBE]
    assert second.items == [(channels.PROBE, b"x" * 10)]
    snap = b.counters.snapshot()
    assert snap["received"]["messages"] - before == 2
    assert a.counters.snapshot()["sent"]["messages"] - sent_before == 1
    assert a.counters.snapshot()["sent"]["bytes"] >= 10 + len(channels.PROBE)


def test_a_raising_handler_does_not_stop_delivery(pair):
    a, b = pair
    got = Inbox()

    def broken(channel, data):
        raise RuntimeError("handler bug")
    b.subscribe("CONTRACT_X", broken)
    b.subscribe("CONTRACT_X", got)
    time.sleep(0.2)
    for i in range(3):
        a.publish("CONTRACT_X", bytes([i]))
    assert [d for _, d in got.wait(3)] == [b"\x00", b"\x01", b"\x02"]


def test_handlers_run_one_at_a_time(pair):
    a, b = pair
    running, most, lock = [0], [0], threading.Lock()
    done = Inbox()

    def slow(channel, data):
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
        time.sleep(0.01)
        with lock:
            running[0] -= 1
        done(channel, data)
    b.subscribe("CONTRACT_S.*", slow)
    b.subscribe("CONTRACT_T.*", slow)
    time.sleep(0.2)
    for i in range(20):
        a.publish(f"CONTRACT_S{i}", b"")
        a.publish(f"CONTRACT_T{i}", b"")
    assert len(done.wait(40, timeout=10)) == 40
    assert most[0] == 1


def test_the_largest_message_arrives_intact(pair):
    a, b = pair
    assert MAX_ENVELOPE <= MAX_MESSAGE
    got = Inbox()
    b.subscribe("CONTRACT_BIG", got)
    time.sleep(0.2)
    data = bytes(range(256)) * (MAX_ENVELOPE // 256)
    a.publish("CONTRACT_BIG", data)
    assert got.wait(1)[0][1] == data


def test_close_stops_delivery_and_publishing(pair):
    a, b = pair
    got = Inbox()
    b.subscribe("CONTRACT_C", got)
    time.sleep(0.2)
    b.close()
    b.close()                                        # idempotent
    a.publish("CONTRACT_C", b"late")
    time.sleep(0.3)
    assert got.items == []
    with pytest.raises(BusError, match="closed"):
        b.publish("CONTRACT_C", b"after close")
