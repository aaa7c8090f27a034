"""Acks on the request/reply protocol: a quick reply is its own ack; a slow call is acked."""
import time

from mrtm.teambus import channels
from mrtm.bridge.rpc import ACK_DELAY_S, RpcEndpoint
from mrtm.teambus import MemoryBus
from mrtm.core.calls import Reply, Request

ACKS = channels.acks_to(channels.TEAM_PREFIX, "tank")
REPLIES = channels.replies_to(channels.TEAM_PREFIX, "tank")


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
    acked_at, replied_at = [], []

    def slow(req):
        time.sleep(0.3)
        return _office(req)

    caller, server, acks, transports = _pair(slow)
    try:
        watcher = transports[0]
        watcher.subscribe(ACKS, lambda ch, data: acked_at.append(time.monotonic()))
        watcher.subscribe(REPLIES, lambda ch, data: replied_at.append(time.monotonic()))
        start = time.monotonic()
        # an ack timeout shorter than the call: without the ack the caller would give up
        reply = caller.call(_request(1), 0.2)
        assert reply.ok and reply.result["office"] == "Office-7412"
        assert len(acks) >= 1 and acked_at[0] - start < 0.2
        assert not replied_at or acked_at[0] < replied_at[0]
    finally:
        for t in (caller, server, *transports):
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


def test_a_copy_after_the_reply_was_dropped_is_acked_not_run_again():
    runs = []

    def counted(req):
        runs.append(req.id)
        return _office(req)

    caller, server, acks, transports = _pair(counted, ack_delay=0.4)
    try:
        req = _request(1, deadline_s=10.0)
        assert caller.call(req, 0.5).ok and acks == []
        time.sleep(1.4)             # past REPLY_TTL_S (to 1.25x): only the tombstone is left
        from mrtm.teambus import codec
        data = codec.encode_request(req, codec.wire_fingerprints()[req.qualname])
        transports[1].publish(channels.request(channels.TEAM_PREFIX, "cobot1", "Directory",
                                               "people2office"), data)
        deadline = time.monotonic() + 1.0
        while not acks and time.monotonic() < deadline:
            time.sleep(0.01)
        assert len(acks) == 1 and runs == [req.id]
        assert server.counters.snapshot()["dropped"].get("answered") == 1
    finally:
        for t in (caller, server, *transports):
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
