"""Every robot speaking only as itself: per-robot signatures under a signed team roster.
A member with a valid key of its own cannot speak for another, offer or answer what the
roster does not grant it, and is dropped once a roster revoking it arrives."""
import time

import pytest

from mrtm import catalogue
from mrtm.collab import messages as cm
from mrtm.collab.status import GuideCommand, GuideStatus, Member, TourRecord
from mrtm.core.calls import Reply, Request
from mrtm.core.errors import ConfigError
from mrtm.core.registry import Announce, Position
from mrtm.teambus import MemoryBus, channels
from mrtm.wire import codec, collab_codec
from mrtm.security.identity import (Roster, load_identity, load_roster,
                                   write_identity)
from mrtm.security.keys import KeyFileError
from mrtm.wire.opener import open_team_bus
from mrtm.security.identity import make_team
from mrtm.tools.keygen import main as keygen

MEMBERS = {"tank": ("receptionist", ("Speech",)),
           "directory": ("agent", ("Directory",)),
           "cobot1": ("companion", ("Escort", "Navigation", "TourGuide")),
           "cobot3": ("companion", ("Escort",)),
           "operator": ("operator", ())}


@pytest.fixture
def team(tmp_path, monkeypatch):
    roster = make_team(tmp_path, MEMBERS, "test-team")
    bus = MemoryBus()
    # memory:// URLs are not in the table: open the members on one in-memory bus
    from mrtm.teambus import transports
    monkeypatch.setattr(transports, "open_transport", lambda url: bus.transport())
    opened = []

    def member(name):
        t = open_team_bus("memory:", name, identity_file=str(tmp_path / f"{name}.id"),
                          roster_file=str(roster))
        opened.append(t)
        return t
    yield tmp_path, member
    for t in opened:
        t.close()


class Heard:
    def __init__(self, transport, pattern=".*"):
        self.items = []
        transport.subscribe(pattern, lambda ch, data: self.items.append((ch, data)))

    def wait(self, n=1, timeout=2.0):
        end = time.monotonic() + timeout
        while len(self.items) < n and time.monotonic() < end:
            time.sleep(0.01)
        return self.items


def _announce(robot, provides):
    a = Announce(robot, "companion", frozenset(provides), True, Position(), 1, 6.0,
                 codec.wire_fingerprints(provides), catalogue.catalogue_fingerprint())
    return codec.encode_announce(a, int(time.time() * 1e6))


def _quiet(heard, seconds=0.3):
    time.sleep(seconds)
    return heard.items == []


def test_each_robot_signs_as_itself_and_is_heard(team):
    _, member = team
    tank, cobot1 = member("tank"), member("cobot1")
    assert tank.sender == "tank"
    heard = Heard(tank.transport, channels.ANNOUNCE)
    cobot1.transport.publish(channels.ANNOUNCE, _announce("cobot1", {"Escort"}))
    assert heard.wait()
    kind, a = codec.decode(heard.items[0][1])
    assert kind == "announce" and a.robot_id == "cobot1"


@pytest.mark.parametrize("channel, payload, reason", [
    # cobot3, a member with a valid key of its own, speaking for tank
    (channels.ANNOUNCE, lambda: _announce("tank", {"Speech"}), "sender_mismatch"),
    (channels.reply("MRTM_", "cobot1", "Speech", "say"),
     lambda: codec.encode_reply(catalogue.method("Speech", "say"),
                                Reply("cobot1-1-aa", "tank", 0, "", {})), "sender_mismatch"),
    (channels.ack("MRTM_", "cobot1"), lambda: codec.encode_ack("cobot1-1-aa", "tank"),
     "sender_mismatch"),
    (channels.STATUS, lambda: collab_codec.encode_status(GuideStatus("cobot1", 1)),
     "sender_mismatch"),
    (channels.collab("cobot1"), lambda: collab_codec.encode(cm.Commit(
        sender="cobot1", sender_inc=1, to="cobot1", to_inc=1, tid="t", pid="p", epoch=9)),
     "sender_mismatch"),
    # ... or offering and answering what the roster does not grant it
    (channels.ANNOUNCE, lambda: _announce("cobot3", {"Escort", "Directory"}), "not_granted"),
    (channels.reply("MRTM_", "tank", "Directory", "people2office"),
     lambda: codec.encode_reply(catalogue.method("Directory", "people2office"),
                                Reply("tank-1-aa", "cobot3", 0, "", {"office": "Office-1"})),
     "not_granted"),
    (channels.command("cobot1"), lambda: collab_codec.encode_command(GuideCommand(
        "cobot1", "remove", Member("p1"), (), "x")), "not_granted"),
    # ... or handing a guide a visitor's data: only receptionists and operators do
    (channels.request("MRTM_", "cobot1", "TourGuide", "registerVisitor"),
     lambda: _register("cobot3"), "not_granted"),
    (channels.RECORD, lambda: collab_codec.encode_record(TourRecord(
        "cobot1", 1, 1, "Office-7001", "research", "lab_intro")), "sender_mismatch"),
    # ... or sending a request that does not decode in another's name: its BadArguments
    # would tell that caller its call failed
    (channels.request("MRTM_", "directory", "Directory", "people2office"),
     lambda: _malformed("tank"), "sender_mismatch"),
])
def test_a_member_cannot_speak_for_another_or_beyond_its_grant(team, channel, payload, reason):
    _, member = team
    # a call's message is checked by the robot it is addressed to (its tag is theirs)
    receiver, cobot3 = member(channels.addressee(channel) or "tank"), member("cobot3")
    heard = Heard(receiver.transport)
    before = receiver.transport.counters.snapshot()["dropped"].get(reason, 0)
    cobot3.transport.publish(channel, payload())
    assert _quiet(heard)
    assert receiver.transport.counters.snapshot()["dropped"].get(reason, 0) == before + 1


def _malformed(caller: str) -> bytes:
    """A people2office request of ``caller`` whose name is not UTF-8."""
    m = catalogue.method("Directory", "people2office")
    data = codec.encode_request(Request(f"{caller}-1-aa", caller, "directory", "Directory",
                                        "people2office", {"personName": "Manuela VeloXX"},
                                        time.time() + 5), codec.wire_fingerprint(m))
    bad = data.replace(b"VeloXX", b"Velo\xff\xc3")
    with pytest.raises(codec.DecodeError) as e:
        codec.decode(bad, channels.request("MRTM_", "directory", "Directory", "people2office"))
    assert e.value.header is not None and e.value.header.caller == caller
    return bad


def _register(caller: str) -> bytes:
    m = catalogue.method("TourGuide", "registerVisitor")
    args = {"taskId": "cobot1:ab-1", "visitor": "v-00000001", "name": "", "age": "",
            "origin": "", "interests": "people", "picture": "", "language": "", "consent": False}
    return codec.encode_request(Request(f"{caller}-1-aa", caller, "cobot1", "TourGuide",
                                        "registerVisitor", args, time.time() + 5),
                                codec.wire_fingerprint(m))


def test_what_is_granted_passes(team):
    _, member = team
    tank, cobot3, op = member("tank"), member("cobot3"), member("operator")
    heard = Heard(member("cobot1").transport)
    cobot3.transport.publish(channels.ANNOUNCE, _announce("cobot3", {"Escort"}))
    op.transport.publish(channels.command("cobot1"), collab_codec.encode_command(GuideCommand(
        "cobot1", "remove", Member("p1"), (), "x")))
    tank.transport.publish(channels.request("MRTM_", "cobot1", "TourGuide", "registerVisitor"),
                 _register("tank"))          # the receptionist hands a guide its visitor
    assert len(heard.wait(3)) == 3


def test_an_outsider_and_a_forged_signature_are_dropped(team, tmp_path):
    folder, member = team
    tank = member("tank")
    heard = Heard(tank.transport)
    stranger = write_identity(tmp_path / "mallory.id", "mallory")
    # a process signing with a key the roster does not list, under a member's name
    from mrtm.teambus import transports
    from mrtm.security.identity import RobotScheme, RosterHolder
    from mrtm.security.signing import SignedTransport
    holder = RosterHolder(load_roster(folder / "roster.json"))
    fake = type(stranger)("cobot1", stranger.key)
    forger = SignedTransport(transports.open_transport("memory:"), RobotScheme(holder, fake),
                             "cobot1")
    forger.publish(channels.ANNOUNCE, _announce("cobot1", {"Escort"}))
    outsider = SignedTransport(transports.open_transport("memory:"),
                               RobotScheme(holder, stranger), "mallory")
    outsider.publish(channels.ANNOUNCE, _announce("mallory", set()))
    assert _quiet(heard)
    dropped = tank.transport.counters.snapshot()["dropped"]
    assert dropped.get("bad_signature") == 1 and dropped.get("unknown_sender") == 1


def test_a_revoked_robot_is_dropped_once_the_new_roster_arrives(team):
    folder, member = team
    tank, cobot3, op = member("tank"), member("cobot3"), member("operator")
    heard = Heard(tank.transport, channels.ANNOUNCE)
    cobot3.transport.publish(channels.ANNOUNCE, _announce("cobot3", {"Escort"}))
    assert heard.wait()
    # a forged roster (signed by a member, not the authority) changes nothing
    mine = load_identity(folder / "cobot3.id")
    members = load_roster(folder / "roster.json").members()
    forged = Roster.make("test-team", 99, mine.key, {"cobot3": members["cobot3"]})
    op.transport.publish(channels.ROSTER, forged.to_json())
    # the authority revokes cobot3; the operator carries the new roster to the team
    assert keygen(["roster", str(folder / "roster.json"), "--authority",
                   str(folder / "authority.key"), "revoke", "cobot3"]) == 0
    op.transport.publish(channels.ROSTER, (folder / "roster.json").read_bytes())
    end = time.monotonic() + 2
    while tank.roster.roster.version != 2 and time.monotonic() < end:
        time.sleep(0.01)
    assert tank.roster.roster.version == 2 and tank.roster.entry("cobot3") is None
    heard.items.clear()
    cobot3.transport.publish(channels.ANNOUNCE, _announce("cobot3", {"Escort"}))
    assert _quiet(heard)
    assert tank.transport.counters.snapshot()["dropped"].get("unknown_sender") == 1
    # an older roster heard later does not bring it back
    op.transport.publish(channels.ROSTER, forged.to_json())
    time.sleep(0.1)
    assert tank.roster.roster.version == 2


def test_files_that_cannot_be_used_are_named(tmp_path):
    with pytest.raises(KeyFileError, match="identity file .*cannot open"):
        load_identity(tmp_path / "missing.id")
    bad = tmp_path / "bad.id"
    bad.write_text("cobot1 nothex\n")
    bad.chmod(0o600)
    with pytest.raises(KeyFileError, match="not NAME and a hex Ed25519 key"):
        load_identity(bad)
    (tmp_path / "roster.json").write_text('{"roster": {}, "signature": ""}')
    with pytest.raises(ConfigError, match="not a team roster"):
        load_roster(tmp_path / "roster.json")
    make_team(tmp_path / "t", {"tank": ("receptionist", ("Speech",))})
    tampered = (tmp_path / "t" / "roster.json").read_text().replace('"Speech"', '"Directory"')
    (tmp_path / "t" / "roster.json").write_text(tampered)
    with pytest.raises(ConfigError, match="not the team authority's"):
        load_roster(tmp_path / "t" / "roster.json")


def test_a_team_on_its_shared_key_never_loads_ed25519():
    """The MRTMs, the opener and the wire import ``cryptography`` only when a roster or an
    identity is used (it costs every process 8 MB of RSS)."""
    import subprocess
    import sys
    code = ("import sys; sys.modules['numpy'] = None\n"
            "import mrtm.lcmbus.lcm_mrtm, mrtm.wire.opener, mrtm.wire.decoders, "
            "mrtm.wire.admission, mrtm.wire.logs, mrtm.security.identity\n"
            "print(sorted(m for m in sys.modules if m.startswith('cryptography')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def _version(data: bytes, tag_len: int) -> int:
    return data[len(data) - tag_len - 4]


def test_a_calls_messages_carry_the_pairs_mac_and_only_its_addressee_checks_them(team):
    from mrtm.security.signing import MAC_LEN
    _, member = team
    tank, cobot1, cobot3 = member("tank"), member("cobot1"), member("cobot3")
    wire = Heard(cobot1.bare)                      # the envelopes as they travel
    heard, overheard = Heard(cobot1.transport), Heard(cobot3.transport)
    m = catalogue.method("Directory", "people2office")
    channel = channels.request("MRTM_", "cobot1", "Directory", "people2office")
    req = codec.encode_request(Request("tank-1-aa", "tank", "cobot1", "Directory",
                                       "people2office", {"personName": "Reid"},
                                       time.time() + 5), codec.wire_fingerprint(m))
    tank.transport.publish(channel, req)
    assert heard.wait() and heard.items == [(channel, req)]
    envelope = wire.items[0][1]
    assert _version(envelope, MAC_LEN) == 4                 # 32 bytes of MAC, not 64 of
    tank.transport.publish(channels.ANNOUNCE, _announce("tank", {"Speech"}))
    assert wire.wait(2)
    assert _version(wire.items[1][1], 64) == 3              # what all verify stays signed
    # a third member hears the call's bytes but cannot check them: dropped, named so
    assert [ch for ch, _ in overheard.wait()] == [channels.ANNOUNCE]
    assert cobot3.transport.counters.snapshot()["dropped"]["not_addressed"] == 1


def test_a_member_cannot_tag_a_call_as_another_with_its_own_pair_key(team):
    from mrtm.security.identity import Identity, RobotScheme
    from mrtm.security.signing import EnvelopeCodec
    folder, member = team
    cobot1 = member("cobot1")
    heard = Heard(cobot1.transport)
    # cobot3 writes an envelope naming tank as its sender, with the key it shares with
    # cobot1 (the only pair key it has with cobot1): not tank's
    scheme = RobotScheme(cobot1.roster, load_identity(folder / "cobot3.id"))
    scheme.identity = Identity("tank", scheme.identity.key)  # "tank", with cobot3's key
    forged = EnvelopeCodec(scheme).seal(
        channels.ack("MRTM_", "cobot1"), "tank", b"bootboot", 1, int(time.time() * 1e6),
        codec.encode_ack("cobot1-1-aa", "tank"))
    cobot1.bare.publish(channels.ack("MRTM_", "cobot1"), forged)
    assert _quiet(heard)
    assert cobot1.transport.counters.snapshot()["dropped"]["bad_signature"] == 1


def test_a_revoked_robots_calls_are_dropped_at_once(team):
    folder, member = team
    tank, cobot3, op = member("tank"), member("cobot3"), member("operator")
    channel = channels.ack("MRTM_", "tank")
    heard = Heard(tank.transport, channels.exactly(channel))    # (not the roster's copies)
    cobot3.transport.publish(channel, codec.encode_ack("tank-1-aa", "cobot3"))
    assert heard.wait()
    assert keygen(["roster", str(folder / "roster.json"), "--authority",
                   str(folder / "authority.key"), "revoke", "cobot3"]) == 0
    op.transport.publish(channels.ROSTER, (folder / "roster.json").read_bytes())
    end = time.monotonic() + 2
    while tank.roster.entry("cobot3") is not None and time.monotonic() < end:
        time.sleep(0.01)
    heard.items.clear()
    cobot3.transport.publish(channel, codec.encode_ack("tank-2-aa", "cobot3"))
    assert _quiet(heard)
    assert tank.transport.counters.snapshot()["dropped"]["unknown_sender"] == 1


def test_a_pair_key_is_the_same_from_either_side_and_its_own_for_each_pair():
    from mrtm.security.identity import _ed25519, public_raw
    from mrtm.security.pairwise import PairKeyError, pair_key
    ed = _ed25519()
    keys = {n: ed.Private.generate() for n in ("a", "b", "c")}
    seed = {n: k.private_bytes(ed.Encoding.Raw, ed.PrivateFormat.Raw, ed.NoEncryption())
            for n, k in keys.items()}
    pub = {n: public_raw(k.public_key()) for n, k in keys.items()}
    ab = pair_key(seed["a"], pub["b"], "t", "a", "b")
    assert ab == pair_key(seed["b"], pub["a"], "t", "b", "a") and len(ab) == 32
    assert ab != pair_key(seed["a"], pub["c"], "t", "a", "c")
    assert ab != pair_key(seed["a"], pub["b"], "other team", "a", "b")
    low_order = ((2 ** 255 - 19) - 1).to_bytes(32, "little")      # y = -1: u = 0
    with pytest.raises(PairKeyError):
        pair_key(seed["a"], low_order, "t", "a", "x")
