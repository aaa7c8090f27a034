"""The team-bus wire format: round trips, the catalogue check, and what is dropped."""
import math

import pytest

import mrtm_lcm
from mrtm.catalogue import MappingError, method, methods
from mrtm.core.calls import Reply, Request
from mrtm.core.errors import BadArguments
from mrtm.core.registry import Announce, Position
from mrtm.wire import codec


@pytest.mark.parametrize("m", methods(), ids=lambda m: m.qualname)
def test_lcm_structs_line_up_with_the_catalogue(m):
    codec.check_lcm(m)


def test_check_lcm_names_the_field(monkeypatch):
    m = method("Escort", "escort")
    bad = type(m)(m.interface, m.name, m.args[:1] + (type(m.args[0])("when", "time"),),
                  m.returns, m.doc)
    with pytest.raises(MappingError, match="field 'when' is missing"):
        codec.check_lcm(bad)


def test_request_and_reply_round_trip_with_times():
    req = Request("r-1", "tank", "cobot1", "Escort", "escort",
                  {"room": "Office-7412", "start": 1323000000.5, "end": 1323001800.0}, 99.0)
    kind, (back, fp) = codec.decode(codec.encode_request(req, "fp"), "MRTM_REQ.cobot1.Escort.escort")
    assert kind == "request" and back == req and fp == "fp"
    rep = Reply("r-1", "cobot1", 0, "", {"taskId": "cobot1:a-1"})
    kind, got = codec.decode(codec.encode_reply(method("Escort", "escort"), rep))
    assert kind == "reply" and got == rep


def test_same_layout_methods_are_told_apart_by_channel_and_header():
    req = Request("r-2", "tank", "cobot1", "Navigation", "cancelTask", {"taskId": "t"}, 9.0)
    data = codec.encode_request(req, "fp")
    assert codec.decode(data)[1][0].interface == "Navigation"
    assert codec.decode(data, "MRTM_REQ.cobot1.Navigation.cancelTask")[1][0] == req


@pytest.mark.parametrize("args, problem", [
    ({"personName": 3}, "must be a string"),
    ({}, "'personName' is missing"),
    ({"personName": "a", "extra": 1}, "takes no argument 'extra'"),
])
def test_bad_arguments_name_the_field(args, problem):
    req = Request("r", "tank", "x", "Directory", "people2office", args, 1.0)
    with pytest.raises(BadArguments, match=problem):
        codec.encode_request(req, "fp")


@pytest.mark.parametrize("data, reason", [
    (b"", "truncated"), (b"1234567", "truncated"), (b"not an mrtm message", "unknown_type"),
])
def test_garbage_is_a_decode_error_with_a_reason(data, reason):
    with pytest.raises(codec.DecodeError) as err:
        codec.decode(data)
    assert err.value.reason == reason


def test_truncated_and_forged_messages_are_malformed():
    a = Announce("cobot1", "companion", {"Escort"}, True, Position("Elevator-1", 1), 1, 6.0)
    data = codec.encode_announce(a, 0)
    assert codec.decode(data)[1] == a
    with pytest.raises(codec.DecodeError, match="malformed"):
        codec.decode(data[:-5])
    forged = mrtm_lcm.announce_t()
    forged.robot, forged.lease_s = "ghost", math.nan
    with pytest.raises(codec.DecodeError, match="lease nan"):
        codec.decode(forged.encode())
    bad_time = mrtm_lcm.escort_escort_req_t()
    bad_time.header.id, bad_time.header.caller = "r", "tank"
    bad_time.header.iface, bad_time.header.method = "Escort", "escort"
    bad_time.room, bad_time.start, bad_time.end = "Office-7412", "soon", "later"
    with pytest.raises(codec.DecodeError) as err:
        codec.decode(bad_time.encode())
    assert err.value.reason == "bad_arguments" and err.value.header.id == "r"


def test_a_leaving_announce_names_the_robot():
    a = Announce("cobot1", "companion", {"Escort"}, True, Position(), 3, 6.0)
    kind, value = codec.decode(codec.encode_announce(a, 0, leaving=True))
    assert isinstance(value, codec.Leaving) and value == "cobot1"
