"""The bandwidth benchmark's reading of a team-bus log, on a log whose answer is known:
signed envelopes of the real codecs, written as lcm-logger writes them."""
from __future__ import annotations

import lcm
import pytest

from mrtm import catalogue
from mrtm.benchmarks.bandwidth import analyse
from mrtm.wire.logs import log_opener
from mrtm.core.calls import Reply, Request
from mrtm.teambus import channels
from mrtm.wire.codec import (ACCEPTED, encode_ack, encode_probe, encode_reply,
                                encode_request, wire_fingerprints)
from mrtm.security.identity import RobotScheme, RosterHolder, load_identity, load_roster
from mrtm.security.signing import EnvelopeCodec

T0 = 1_700_000_000          # a whole second, the log's first


@pytest.fixture
def team(tmp_path):
    from mrtm.security.identity import make_team
    roster = make_team(tmp_path / "team", {"tank": ("receptionist", ("Speech",)),
                                           "cobot1": ("companion", ("Speech",))})
    holder = RosterHolder(load_roster(roster))
    sealers = {name: EnvelopeCodec(RobotScheme(holder, load_identity(
        tmp_path / "team" / f"{name}.id"))) for name in ("tank", "cobot1")}
    return roster, sealers


def test_calls_and_seconds_of_a_known_log(tmp_path, team):
    roster, sealers = team
    path = tmp_path / "team_bus.lcmlog"
    out = lcm.EventLog(str(path), "w", overwrite=True)
    sizes: dict[str, list[int]] = {}
    seq = iter(range(1, 100))

    def write(at_s: float, channel: str, sender: str, payload: bytes, what: str) -> None:
        utime = int((T0 + at_s) * 1e6)
        data = sealers[sender].seal(channel, sender, b"bootboot", next(seq), utime, payload)
        out.write_event(utime, channel, data)
        sizes.setdefault(what, []).append(len(data))

    say = catalogue.method("Speech", "say")
    req = encode_request(Request("7", "tank", "cobot1", "Speech", "say", {"message": "hello", "language": ""},
                                 T0 + 10.0), wire_fingerprints()["Speech.say"])
    write(0.1, channels.PROBE, "tank", encode_probe("tank", int(T0 * 1e6)), "probe")
    write(1.2, channels.request("MRTM_", "cobot1", "Speech", "say"), "tank", req, "request")
    write(1.3, channels.ack("MRTM_", "tank"), "cobot1", encode_ack("7", "cobot1", ACCEPTED),
          "ack")
    write(1.4, channels.request("MRTM_", "cobot1", "Speech", "say"), "tank", req, "request")
    write(1.5, channels.reply("MRTM_", "tank", "Speech", "say"), "cobot1",
          encode_reply(say, Reply("7", "cobot1")), "reply")
    write(3.5, channels.PROBE, "cobot1", encode_probe("cobot1", int(T0 * 1e6)), "probe")
    out.close()

    got = analyse(path, log_opener(roster))
    call = 2 * sizes["request"][0] + sizes["ack"][0] + sizes["reply"][0]
    assert (got["calls"], got["requests_resent"], got["calls_unanswered"]) == (1, 1, 0)
    assert got["request_bytes"] == 2 * sizes["request"][0]      # the copy counts
    assert (got["ack_bytes"], got["reply_bytes"]) == (sizes["ack"][0], sizes["reply"][0])
    assert got["bytes_per_call"] == call
    payloads = 2 * len(req) + len(encode_ack("7", "cobot1", ACCEPTED)) + len(
        encode_reply(say, Reply("7", "cobot1")))
    assert got["payload_bytes_per_call"] == payloads < call
    assert got["by_method"] == {"Speech.say": {k: got[k] for k in (
        "calls", "request_bytes", "reply_bytes", "ack_bytes", "bytes_per_call",
        "payload_bytes_per_call")}}
    # second 1 holds the call; seconds 0, 2 and 3 a probe or nothing
    assert got["demo_peak_bytes_s"] == got["demo_peak_calls_bytes_s"] == call
    assert got["demo_peak_at_s"] == 1
    assert got["demo_peak_bytes_by_kind"] == {
        "request": 2 * sizes["request"][0], "reply": sizes["reply"][0], "ack": sizes["ack"][0]}
    per_second = sorted([sizes["probe"][0], call, 0, sizes["probe"][1]])
    assert got["demo_median_bytes_s"] == (per_second[1] + per_second[2]) / 2
    assert got["demo_seconds"] == 3.4 and got["demo_messages_undecoded"] == 0
    assert got["paper_peak_bytes_s"] == 125.0
    assert got["demo_by_kind"]["request"] == {"messages": 2, "bytes_each": sizes["request"][0],
                                              "bytes_s": round(2 * sizes["request"][0] / 3.4, 1)}
    assert got["demo_by_kind"]["probe"]["messages"] == 2


def test_a_log_without_messages_is_named(tmp_path, team):
    roster, _ = team
    path = tmp_path / "empty.lcmlog"
    lcm.EventLog(str(path), "w", overwrite=True).close()
    with pytest.raises(ValueError, match="no team-bus message"):
        analyse(path, log_opener(roster))
