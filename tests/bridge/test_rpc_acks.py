"""Acks on the request/reply protocol: a quick reply is its own ack; a slow call is acked."""
import threading
import time

import pytest

from mrtm.bridge.rpc import ACK_DELAY_S, NotAccepted, RpcEndpoint
from mrtm.core.calls import Reply, Request
from mrtm.teambus import MemoryBus, channels

ACKS = channels.acks_to(channels.TEAM_PREFIX, "tank")
REPLIES = channels.replies_to(channels.TEAM_PREFIX, "tank")
ACK_TIMEOUT_S = 1.0


def _pair(handler, ack_delay=ACK_DELAY_S):
    bus = MemoryBus()
    watcher, caller_t, server_t = bus.transport(), bus.transport(), bus.transport()
    acks = []
    watcher.subscribe(ACKS, lambda ch, data: acks.append(ch))
    server = RpcEndpoint(server_t, "cobot1", ack_delay=ack_delay)
    server.serve(handler)
    caller = RpcEndpoint(caller_t, "tank")
    return caller, server, acks, (watcher, caller_t, server_t)


def _request(n, deadline_s=3.0):
    return Request(f"tank-{n}-aa", "tank", "cobot1", "Directory", "people2office",
                   {"personName": "Manuela Veloso"}, time.time() + deadline_s)


def _until(cond, timeout=5.0):
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.01)


def _office(req):
    return Reply.success(req, "cobot1", {"office": "Office-7412"})


def test_a_quick_call_sends_no_ack():
    # a delay no scheduling hiccup reaches, so the test proves the rule, not the timing
    caller, server, acks, transports = _pair(_office, ack_delay=0.4)
    try:
        for n in range(20):
            assert caller.call(_request(n), 1.0).result["office"] == "Office-7412"
        time.sleep(0.5)
        assert acks == []
    finally:
        for t in (caller, server, *transports):
            t.close()


def test_a_slow_call_is_acked_before_its_reply():
    acked = threading.Event()
    acked_at, replied_at = [], []

    def slow(req):
        # runs until the caller has its ack (the reply cannot stand in for it), then longer
        # than the caller's ack timeout: without the ack it would have given up
        assert acked.wait(5.0), "no ack while the call ran"
        time.sleep(1.5 * ACK_TIMEOUT_S)
        return _office(req)

    caller, server, acks, transports = _pair(slow)
    try:
        watcher = transports[0]
        watcher.subscribe(ACKS, lambda ch, data: acked_at.append(time.monotonic()) or acked.set())
        watcher.subscribe(REPLIES, lambda ch, data: replied_at.append(time.monotonic()))
        start = time.monotonic()
        reply = caller.call(_request(1, deadline_s=10.0), ACK_TIMEOUT_S)
        assert reply.ok and reply.result["office"] == "Office-7412"
        _until(lambda: replied_at)                     # the watcher reads on its own thread
        assert acked_at[0] < replied_at[0]
        assert acked_at[0] - start >= ACK_DELAY_S      # the ack waits for its delay first
    finally:
        for t in (caller, server, *transports):
            t.close()


def test_no_ack_within_the_ack_timeout_is_not_accepted():
    bus = MemoryBus()
    watcher, caller_t = bus.transport(), bus.transport()
    sent = []
    watcher.subscribe(channels.requests_to(channels.TEAM_PREFIX, "cobot1"),
                      lambda ch, data: sent.append(time.monotonic()))
    # nobody serves cobot1: its requests go out and nothing answers
    caller = RpcEndpoint(caller_t, "tank")
    try:
        start = time.monotonic()
        with pytest.raises(NotAccepted, match="cobot1 did not accept"):
            caller.call(_request(1), 0.3)
        assert time.monotonic() - start >= 0.3 and len(sent) >= 2    # resent meanwhile
        assert len(caller.pending) == 0                               # nothing left waiting
    finally:
        for t in (caller, watcher, caller_t):
            t.close()


def test_without_delay_every_request_is_acked_at_once():
    bus = MemoryBus()
    watcher, caller_t, server_t = bus.transport(), bus.transport(), bus.transport()
    acks = []
    watcher.subscribe(ACKS, lambda ch, data: acks.append(ch))
    server = RpcEndpoint(server_t, "cobot1", ack_delay=0)
    server.serve(_office)
    caller = RpcEndpoint(caller_t, "tank")
    try:
        for n in range(5):
            assert caller.call(_request(n), 0.5).ok
        deadline = time.monotonic() + 1.0
        while len(acks) < 5 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert len(acks) == 5
    finally:
        for t in (caller, server, watcher, caller_t, server_t):
            t.close()


def test_a_reply_that_cannot_be_encoded_is_a_clear_failure():
    caller, server, acks, transports = _pair(
        lambda req: Reply.success(req, "cobot1", {"office": "bad\udcff"}))
    try:
        reply = caller.call(_request(1), 0.5)
        assert not reply.ok and "cannot be encoded" in reply.error
        assert len(server.cache) == 1 and not server.cache._running
    finally:
        for t in (caller, server, *transports):
            t.close()
