"""docs/protocol.md is what a client is built from: its worked example, tables and
constants are the code's."""
import hashlib
import logging
import time
import inspect
import re
from pathlib import Path

import mrtm_lcm

from mrtm import catalogue
from mrtm.bridge import rpc
from mrtm.bridge.config import parse_config
from mrtm.security import signing
from mrtm.core import errors
from mrtm.wire import codec
from mrtm.core.deadlines import HOP_MARGIN_S

DOC = (Path(__file__).resolve().parents[2] / "docs" / "protocol.md").read_text()


def _table(heading_cell: str) -> list[list[str]]:
    """Rows of the markdown table whose header starts with ``heading_cell``."""
    lines = DOC.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"| {heading_cell} |"))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip().strip("`") for c in line.strip("|").split("|")])
    return rows


def test_the_worked_example_computes_as_written():
    sig = "Directory.people2office(string personName)->(string office,string person)"
    method_fp = hashlib.sha256(sig.encode()).hexdigest()[:16]
    req = mrtm_lcm.directory_people2office_req_t._get_packed_fingerprint()
    rep = mrtm_lcm.directory_people2office_rep_t._get_packed_fingerprint()
    wire = hashlib.sha256(method_fp.encode("ascii") + req + rep).hexdigest()[:16]
    m = catalogue.method("Directory", "people2office")
    assert wire == codec.wire_fingerprint(m)
    for value in (sig, method_fp, req.hex(), rep.hex(), wire):
        assert value in DOC


def test_every_method_fingerprint_and_signature_is_listed():
    rows = {r[0]: r for r in _table("method | signature")}
    assert set(rows) == {m.qualname for m in catalogue.methods()}
    for m in catalogue.methods():
        sig = "%s(%s)->(%s)" % (m.qualname, ",".join(f"{f.type} {f.name}" for f in m.args),
                                ",".join(f"{f.type} {f.name}" for f in m.returns))
        assert rows[m.qualname][1:] == [sig, codec.wire_fingerprint(m)]


def test_the_status_codes_are_the_codes():
    rows = {int(r[0]): r[1] for r in _table("code | name")}
    assert rows.pop(0) == "OK" and rows.pop(-1) == "accepted"
    assert rows == {code: cls.__name__ for code, cls in errors._BY_CODE.items()}
    assert codec.ACCEPTED == -1


def test_the_timing_and_limits_are_the_code_defaults():
    config = parse_config({"robot": "app", "kind": "agent", "team_bus": "udpm://239.255.1.1:7000?ttl=0"})
    endpoint_resends = inspect.signature(rpc.RpcEndpoint).parameters["resends"].default
    assert round(config.ack_timeout_s / (endpoint_resends + 1), 3) == 0.1
    assert "every **100 ms**" in DOC and "ack timeout, 0.5 s" in DOC
    assert rpc.ACK_DELAY_S == 0.02 and "within **20 ms**" in DOC
    assert rpc.REPLY_TTL_S == 1.0 and "the reply is kept **1 s**" in DOC
    assert HOP_MARGIN_S == 0.05 and "less **50 ms**" in DOC
    assert codec.MAX_ID == 128 and "1 to 128 characters" in DOC
    assert signing.MAX_PAYLOAD == 64 * 1024 and "over 64 KiB" in DOC
    assert signing.DEFAULT_WINDOW_S == 10.0 and "more than 10 s away" in DOC
    assert signing.REPLAY_WINDOW == 64 and "a window of 64" in DOC
    assert signing.VERSION == 2 and signing.MAGIC == b"MRS"
    assert (config.announce_period_s, config.lease_s) == (2.0, 6.0)
    long = codec.encode_ack("1", "tank", 1, "x" * 5000)
    assert len(mrtm_lcm.reply_header_t.decode(long).error) == 1000 and "1,000 characters" in DOC


def test_the_deadline_table_is_the_catalogue():
    rows = {r[0]: r[1] for r in _table("method | its deadline (s)")}
    for m in catalogue.methods():
        row = next(v for k, v in rows.items() if m.qualname in k.replace(", ", " ").split()
                   or m.qualname == k)
        assert float(re.match(r"[\d.]+", row).group()) == m.deadline_s, m.qualname


def test_the_caller_id_rule_is_the_channel_rule():
    from mrtm.core.ids import ID
    assert ID.pattern == "[A-Za-z0-9_-]{1,64}" and f"`{ID.pattern}`" in DOC


def test_the_directory_rules_are_the_code():
    from mrtm.behaviours import directory
    from mrtm.paths import config_path
    assert directory.CLOSE == 0.8 and "ratio of at least 0.8" in DOC
    assert directory.MARGIN == 0.1 and "within 0.1 of the best" in DOC
    assert directory.MAX_CANDIDATES == 5 and "at most five candidates" in DOC
    assert directory.LONGEST == 100 and "over 100 characters is only compared whole" in DOC
    shipped = directory.Directory.load(config_path("directory.yaml"))
    assert shipped.people2office("manuela") == {"office": "Office-7002",
                                                "person": "Manuela Veloso"}
    assert shipped.people2office("Manuel") == {"office": "Office-4010", "person": "Manuel Ruiz"}
    for name in ("Manu", "Manuell"):
        try:
            shipped.people2office(name)
        except errors.Ambiguous as exc:
            assert f"`{exc}`" in DOC
        else:
            raise AssertionError(f"{name!r} found one person")


def test_the_probe_answer_delay_is_the_code():
    from mrtm.bridge import mrtm
    assert mrtm.PROBE_ANSWER_SPACING_S == 0.02 and "(20 ms later" in DOC
    assert mrtm.PROBE_SPREAD_PER_ROBOT_S == 0.01 and "up to 10 ms per robot it knows" in DOC


def _signed_tank(runs):
    """A MemoryBus with 'tank' serving the directory on a signed team bus, a signed caller
    'app' and a raw transport that sees the bytes as they travel."""
    from mrtm.bridge.rpc import RpcEndpoint
    from mrtm.core.calls import Reply
    from mrtm.teambus import MemoryBus
    key = b"k" * 32
    bus = MemoryBus()
    server = RpcEndpoint(signing.SignedTransport(bus.transport(), key, "tank"), "tank")

    def handler(req):
        runs.append(req.id)
        return Reply.success(req, "tank", {"office": "Office-7002"})
    server.serve(handler)
    return bus, server, signing.SignedTransport(bus.transport(), key, "app"), bus.transport()


def _request(rid, deadline_s=3.0):
    msg = mrtm_lcm.directory_people2office_req_t()
    h = msg.header
    h.id, h.caller, h.target, h.iface, h.method = rid, "app", "tank", "Directory", "people2office"
    h.fingerprint = codec.wire_fingerprints()["Directory.people2office"]
    h.deadline_utime = int((time.time() + deadline_s) * 1e6)
    msg.personName = "Manuela Veloso"
    return msg.encode()


def _until(predicate, timeout=2.0):
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.005)


def test_a_resend_on_the_team_bus_is_the_request_signed_again():
    assert "**signed again**" in DOC and "byte-for-byte copy is dropped as `replayed`" in DOC
    runs, replies, wire = [], [], []
    bus, server, app, raw = _signed_tank(runs)
    req_channel = "MRTM_REQ.tank.Directory.people2office"
    app.subscribe("MRTM_REP.app.*", lambda ch, data: replies.append(data))
    raw.subscribe(req_channel, lambda ch, data: wire.append(data))
    request = _request("app-1-x")
    app.publish(req_channel, request)
    _until(lambda: replies and wire)
    raw.publish(req_channel, wire[0])                 # the same bytes: a replay
    _until(lambda: server.counters.dropped.get("replayed") == 1)
    time.sleep(0.1)
    assert len(replies) == 1
    app.publish(req_channel, request)                 # the same struct, signed again
    _until(lambda: len(replies) == 2)
    assert runs == ["app-1-x"] and replies[0] == replies[1]     # the cached reply
    server.close()


def test_envelope_drops_and_expired_requests_are_logged_once_each_then_summarised(caplog):
    caplog.set_level(logging.WARNING, logger="mrtm")
    logged = DOC[DOC.index("are also logged") - 400:DOC.index("are also logged")]
    for reason in set(signing.REASONS) - {"internal_error"}:     # that one is a traceback
        assert f"`{reason}`" in logged, reason
    runs = []
    bus, server, app, raw = _signed_tank(runs)
    req_channel = "MRTM_REQ.tank.Directory.people2office"
    for _ in range(3):
        raw.publish(req_channel, b"not signed at all")
    _until(lambda: server.counters.dropped.get("unsigned") == 3)
    app.publish(req_channel, _request("app-2-x", deadline_s=-1))
    _until(lambda: server.counters.dropped.get("expired") == 1)
    lines = [r.getMessage() for r in caplog.records]
    assert sum(": unsigned (" in line for line in lines) == 1, lines
    assert sum("past its deadline" in line for line in lines) == 1, lines
    assert runs == []
    server.close()
