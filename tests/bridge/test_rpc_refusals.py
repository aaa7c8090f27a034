"""The serving side of the request/reply protocol, as a client that knows only the wire sees
it: replies never leak between callers, what can be answered is answered with an exact
code, what cannot is dropped and counted, and a flood is summarised, not logged line by line."""
import logging
import queue
import time

import mrtm_lcm
import pytest

from mrtm.bridge.rpc import RpcEndpoint
from mrtm.teambus import MemoryBus
from mrtm.core.calls import Reply, Request
from mrtm.core.errors import (BadArguments, CatalogueMismatch, NotFound, UnknownInterface,
                              UnknownMethod)
from mrtm.wire import codec

P = "TANK_"
FP = codec.wire_fingerprints()


@pytest.fixture
def tank():
    """An endpoint serving as 'tank' whose directory answers with the name asked for, a
    raw transport on the same bus, and what arrived on the apps' reply and ack channels."""
    bus = MemoryBus()
    server_t, raw = bus.transport(), bus.transport()
    runs = []

    def handler(req):
        runs.append((req.caller, req.id, req.qualname))
        name = req.args.get("personName", "")
        if name == "Nobody":
            raise NotFound("No one called 'Nobody' is in the directory.")
        return Reply.success(req, "tank", {"office": f"office-of-{name}"})

    server = RpcEndpoint(server_t, "tank", prefix=P)
    server.serve(handler)
    heard = queue.Queue()
    raw.subscribe(rf"{P}(REP|ACK)\..*", lambda ch, data: heard.put((ch, data)))
    yield server, raw, heard, runs, bus
    server.close()
    for t in (server_t, raw):
        t.close()


def _raw_request(rid, caller, name, iface="Directory", meth="people2office",
                 fingerprint=None, deadline_s=3.0):
    msg = mrtm_lcm.directory_people2office_req_t()
    h = msg.header
    h.id, h.caller, h.target, h.iface, h.method = rid, caller, "tank", iface, meth
    h.fingerprint = FP["Directory.people2office"] if fingerprint is None else fingerprint
    h.deadline_utime = int((time.time() + deadline_s) * 1e6)
    msg.personName = name
    return msg.encode()


def _next(heard, timeout=2.0):
    ch, data = heard.get(timeout=timeout)
    return ch, codec.decode(data, ch)


def _quiet(heard, seconds=0.3):
    time.sleep(seconds)
    return heard.empty()


def test_two_apps_with_the_same_ids_get_their_own_answers(tank):
    server, raw, heard, runs, _ = tank
    # both apps count from 1, within the reply cache's lifetime
    raw.publish(f"{P}REQ.tank.Directory.people2office", _raw_request("1", "appA", "Ann"))
    ch, (kind, reply) = _next(heard)
    assert ch == f"{P}REP.appA.Directory.people2office" and reply.result["office"] == "office-of-Ann"
    raw.publish(f"{P}REQ.tank.Directory.people2office", _raw_request("1", "appB", "Bob"))
    ch, (kind, reply) = _next(heard)
    assert ch == f"{P}REP.appB.Directory.people2office" and reply.result["office"] == "office-of-Bob"
    # app A reuses its id for another call: another request, not a copy of the first
    raw.publish(f"{P}REQ.tank.Directory.people2office", _raw_request("1", "appA", "Cy"))
    ch, (kind, reply) = _next(heard)
    assert ch == f"{P}REP.appA.Directory.people2office" and reply.result["office"] == "office-of-Cy"
    assert runs == [("appA", "1", "Directory.people2office"), ("appB", "1", "Directory.people2office"),
                    ("appA", "1", "Directory.people2office")]


def test_a_resend_is_answered_from_the_cache_and_run_once(tank):
    server, raw, heard, runs, _ = tank
    data = _raw_request("7", "appA", "Ann")
    for _ in range(3):
        raw.publish(f"{P}REQ.tank.Directory.people2office", data)
    replies = [_next(heard) for _ in range(3)]
    assert {r[1][1].result["office"] for r in replies} == {"office-of-Ann"}
    assert len(runs) == 1


@pytest.mark.parametrize("channel, header, code", [
    ("Foo.bar", ("Foo", "bar"), UnknownInterface.code),
    ("Directory.lookup", ("Directory", "lookup"), UnknownMethod.code),
    # the header names a real method, the channel another: the channel decides
    ("Foo.bar", ("Directory", "people2office"), UnknownInterface.code),
    ("Directoryx", ("Directory", "people2office"), UnknownMethod.code),
])
def test_an_unknown_method_is_answered_on_the_ack_channel(tank, channel, header, code):
    server, raw, heard, runs, _ = tank
    raw.publish(f"{P}REQ.tank.{channel}", _raw_request("5", "appA", "Ann", *header))
    ch, (kind, ack) = _next(heard)
    assert ch == f"{P}ACK.appA" and kind == "ack"
    assert (ack.id, ack.robot, ack.status) == ("5", "tank", code) and not ack.accepted
    assert channel.split(".")[0] in ack.error or header[1] in ack.error
    assert runs == []


def test_an_unknown_method_ends_an_rpc_call_with_its_error(tank):
    server, raw, heard, runs, bus = tank
    t = bus.transport()
    app = RpcEndpoint(t, "appA", prefix=P)
    try:
        # a caller whose catalogue has a method the server's lacks: forged here by channel
        req = Request("appA-1", "appA", "tank", "Directory", "people2office",
                      {"personName": "Ann"}, time.time() + 2)
        t.publish(f"{P}REQ.tank.Directory.whois", codec.encode_request(
            req, FP["Directory.people2office"]))
        ch, (kind, ack) = _next(heard)
        assert ack.status == UnknownMethod.code and "whois" in ack.error
        # and the caller side turns such an ack into the call's error
        with pytest.raises(NotFound):
            app.call(Request("appA-2", "appA", "tank", "Directory", "people2office",
                             {"personName": "Nobody"}, time.time() + 2), 0.5).unwrap()
    finally:
        app.close()
        t.close()


def test_a_refusal_ack_resolves_the_pending_call(tank):
    server, raw, heard, runs, bus = tank
    t = bus.transport()
    app = RpcEndpoint(t, "appA", prefix=P)
    try:
        req = Request("appA-9", "appA", "cobot7", "Directory", "people2office",
                      {"personName": "Ann"}, time.time() + 2)
        # a robot answering the app's request with a refusal on the app's ack channel
        raw_t = bus.transport()
        raw_t.subscribe(rf"{P}REQ\.cobot7\..*", lambda ch, data: raw_t.publish(
            f"{P}ACK.appA", codec.encode_ack("appA-9", "cobot7", UnknownMethod.code,
                                            "cobot7 has no Directory.people2office")))
        reply = app.call(req, 0.5)      # a Timeout otherwise: the refusal ended it
        with pytest.raises(UnknownMethod, match="cobot7 has no"):
            reply.unwrap()
        raw_t.close()
    finally:
        app.close()
        t.close()


def test_a_request_of_another_build_gets_catalogue_mismatch(tank):
    server, raw, heard, runs, _ = tank
    # the same header, but a struct this robot does not know (another lcmtypes build)
    data = bytearray(_raw_request("3", "appA", "Ann"))
    data[:8] = b"\x01\x02\x03\x04\x05\x06\x07\x08"
    raw.publish(f"{P}REQ.tank.Directory.people2office", bytes(data))
    ch, (kind, reply) = _next(heard)
    assert ch == f"{P}REP.appA.Directory.people2office"
    assert reply.status == CatalogueMismatch.code and "cannot read" in reply.error
    # a wrong method fingerprint in the header: the same code, named
    raw.publish(f"{P}REQ.tank.Directory.people2office",
                _raw_request("4", "appA", "Ann", fingerprint="0123456789abcdef"))
    ch, (kind, reply) = _next(heard)
    assert reply.status == CatalogueMismatch.code and "different catalogue" in reply.error
    assert runs == []


def test_malformed_arguments_and_wrong_target_are_answered(tank):
    server, raw, heard, runs, _ = tank
    data = _raw_request("3", "appA", "Ann")
    raw.publish(f"{P}REQ.tank.Directory.people2office", data[:-3])     # truncated argument
    ch, (kind, reply) = _next(heard)
    assert ch == f"{P}REP.appA.Directory.people2office" and reply.status == BadArguments.code
    msg = mrtm_lcm.directory_people2office_req_t.decode(data)
    msg.header.target = "cobot1"                                         # not this robot
    raw.publish(f"{P}REQ.tank.Directory.people2office", msg.encode())
    ch, (kind, reply) = _next(heard)
    assert reply.status == BadArguments.code and "for cobot1" in reply.error
    assert runs == []


@pytest.mark.parametrize("rid, caller, reason", [
    ("", "appA", "malformed"),                # no id: nothing to correlate an answer with
    ("1", "", "malformed"),                   # no caller: no channel to answer on
    ("1", "app A/x", "bad_caller"),           # not a channel-safe id
    ("x" * 200, "appA", "malformed"),         # an id that cannot be a counter
])
def test_what_cannot_be_answered_is_dropped_and_counted(tank, rid, caller, reason):
    server, raw, heard, runs, _ = tank
    before = server.counters.snapshot()["dropped"].get(reason, 0)
    raw.publish(f"{P}REQ.tank.Directory.people2office", _raw_request(rid, caller, "Ann"))
    assert _quiet(heard)
    assert server.counters.snapshot()["dropped"].get(reason, 0) == before + 1
    assert runs == []


def test_noise_on_a_request_channel_is_dropped(tank):
    server, raw, heard, runs, _ = tank
    for data in (b"", b"\x00" * 7, b"garbage that is no request at all",
                 codec.encode_probe("x", 1), codec.encode_ack("1", "x")):
        raw.publish(f"{P}REQ.tank.Directory.people2office", data)
    assert _quiet(heard) and runs == []
    dropped = server.counters.snapshot()["dropped"]
    assert sum(dropped.values()) == 5, dropped


def test_a_flood_of_bad_requests_is_summarised_in_the_log(tank, caplog):
    server, raw, heard, runs, _ = tank
    caplog.set_level(logging.DEBUG, logger="mrtm")
    for i in range(500):
        raw.publish(f"{P}REQ.tank.Directory.people2office", b"junk-%08d" % i)
        raw.publish(f"{P}REQ.tank.Foo.bar", _raw_request(str(i), "appA", "Ann", "Foo", "bar"))
    deadline = time.monotonic() + 5
    while sum(server.counters.snapshot()["dropped"].values()) < 1000 and \
            time.monotonic() < deadline:
        time.sleep(0.05)
    server._drops.flush(force=True)
    lines = [r.getMessage() for r in caplog.records if r.name == "mrtm.bridge.rpc"]
    assert 2 <= len(lines) <= 4, lines
    assert any("998 more requests dropped or refused" in line for line in lines), lines
    assert max(len(line) for line in lines) < 400


def _not_utf8(data: bytes, good: bytes, bad: bytes) -> bytes:
    """``data`` with the bytes ``good`` replaced by as many bytes that are not UTF-8."""
    assert len(good) == len(bad) and data.count(good) == 1
    return data.replace(good, bad)


def test_text_that_is_not_utf8_is_refused_naming_the_argument(tank):
    server, raw, heard, runs, _ = tank
    # 'Manuela Velo\xff\xc3': LCM's decoder would read 'Manuela Velo\ufffd\ufffd', and the
    # directory's close matching would then find Manuela Veloso
    data = _not_utf8(_raw_request("8", "appA", "Manuela VeloXY"), b"XY", b"\xff\xc3")
    raw.publish(f"{P}REQ.tank.Directory.people2office", data)
    ch, (kind, reply) = _next(heard)
    assert ch == f"{P}REP.appA.Directory.people2office" and reply.status == BadArguments.code
    assert "argument 'personName' is not UTF-8 text" in reply.error
    assert runs == [] and server.counters.dropped["bad_arguments"] == 1
    # a header that is not UTF-8 (the id) is refused too, as malformed
    bad_id = _not_utf8(_raw_request("9Z", "appA", "Ann"), b"9Z", b"9\xfe")
    with pytest.raises(codec.DecodeError, match="header id is not UTF-8"):
        codec.decode(bad_id)
    # U+FFFD itself is text like any other: it is taken as sent
    raw.publish(f"{P}REQ.tank.Directory.people2office", _raw_request("10", "appA", "A\ufffdn"))
    ch, (kind, reply) = _next(heard)
    assert reply.status == 0 and reply.result["office"] == "office-of-A\ufffdn"


def test_a_reply_that_is_not_utf8_is_dropped_as_malformed():
    rep = mrtm_lcm.directory_people2office_rep_t()
    rep.header.id, rep.header.robot, rep.office = "1", "tank", "Office-70QQ"
    data = _not_utf8(rep.encode(), b"QQ", b"\xc3\x28")
    with pytest.raises(codec.DecodeError, match="office is not UTF-8") as err:
        codec.decode(data, "TANK_REP.app.Directory.people2office")
    assert err.value.reason == "malformed"
