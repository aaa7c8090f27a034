"""Visitors' personal fields sealed on the team bus: readable to the team's key only, bound
to the message they travel in; routing stays readable."""
import pytest

from mrtm import catalogue
from mrtm.collab import messages as cm
from mrtm.collab.status import GuideStatus, Member, Picture, TourRecord
from mrtm.core.calls import Request
from mrtm.core.errors import BadArguments
from mrtm.wire import codec, collab_codec
from mrtm.wire.codec import DecodeError
from mrtm.security.privacy import Sealer, Unsealable, pseudonym

KEY, OTHER = bytes(range(32)), bytes(range(1, 33))
ANNA = Member(pseudonym(), "Anna", "34", "Spain", "Madrid", ("research", "people"), 0.5)


def test_sealed_fields_open_with_the_key_only():
    s = Sealer(KEY)
    sealed = s.seal("profile", b"Anna", b"where")
    assert b"Anna" not in sealed and s.open("profile", sealed, b"where") == b"Anna"
    for bad in ((Sealer(OTHER), "profile", b"where"), (s, "delta", b"where"),
                (s, "profile", b"elsewhere")):
        with pytest.raises(Unsealable):
            bad[0].open(bad[1], sealed, bad[2])


def test_a_guide_status_carries_profiles_sealed_and_routing_in_clear():
    status = GuideStatus("cobot1", 5, "research", "Office-7412", group=(ANNA,), told=3)
    data = collab_codec.encode_status(status, Sealer(KEY))
    for word in (b"Anna", b"Spain", b"Madrid", b"research\"", b"people"):
        assert word not in data
    assert b"cobot1" in data and ANNA.id.encode() in data     # who, where: readable
    assert collab_codec.decode_status(data, Sealer(KEY)) == status
    blind = collab_codec.decode_status(data)                    # lcm-spy, a recorder
    assert blind.group[0] == Member(ANNA.id, coverage=0.5) and blind.robot == "cobot1"
    with pytest.raises(DecodeError, match="does not open"):
        collab_codec.decode_status(data, Sealer(OTHER))
    # moved into another guide's status, a profile no longer opens
    moved = collab_codec.encode_status(GuideStatus("cobot2", group=()), Sealer(KEY))
    assert moved != data
    with pytest.raises(DecodeError):
        collab_codec.decode_status(data.replace(b"cobot1", b"cobot2"), Sealer(KEY))


REGISTER = catalogue.method("TourGuide", "registerVisitor")
PICTURE = "data:image/svg+xml;base64,PHN2Zz48dGV4dD5BPC90ZXh0Pjwvc3ZnPg=="
PROFILE = {"taskId": "cobot1:ab12cd-1", "visitor": ANNA.id, "name": "Anna", "age": "34",
           "origin": "Spain", "interests": "research,people", "picture": PICTURE,
           "language": "es", "consent": True}


def _register(args, sealer):
    req = Request("r-1", "tank", "cobot1", "TourGuide", "registerVisitor", args, 2e9)
    return codec.encode_request(req, codec.wire_fingerprint(REGISTER), sealer)


def test_a_visitors_registration_travels_sealed_and_opens_only_where_it_is_used():
    data = _register(PROFILE, Sealer(KEY))
    for word in (b"Anna", b"Spain", b"research", b"PHN2Zz"):
        assert word not in data
    assert b"cobot1:ab12cd-1" in data and ANNA.id.encode() in data    # routing: readable
    _, (req, _) = codec.decode(data, "MRTM_REQ.cobot1.TourGuide.registerVisitor")
    assert req.args["name"].startswith("sealed:")      # a CoBot's MRTM passes it on sealed
    assert codec.open_args(REGISTER, req.args, Sealer(KEY)) == PROFILE   # its tour guide
    for sealer, args, problem in (
            (Sealer(OTHER), req.args, "does not open"),
            (None, req.args, "no team key"),
            (Sealer(KEY), {**req.args, "visitor": pseudonym()}, "'name'")):  # moved
        with pytest.raises(BadArguments, match=problem):
            codec.open_args(REGISTER, args, sealer)
    plain = _register(PROFILE, None)        # a team bus without a key: as they are
    assert b"Anna" in plain
    _, (req, _) = codec.decode(plain, "MRTM_REQ.cobot1.TourGuide.registerVisitor")
    assert codec.open_args(REGISTER, req.args, Sealer(KEY)) == PROFILE


def test_who_heard_an_item_and_pictures_are_sealed():
    s = Sealer(KEY)
    record = TourRecord("cobot1", 4, 1_000_000, "Office-7412", "research", "lab_intro",
                        (ANNA.id,))
    data = collab_codec.encode_record(record, s)
    assert ANNA.id.encode() not in data and b"lab_intro" in data
    assert collab_codec.decode_record(data, s) == record
    assert collab_codec.decode_record(data).members == ()              # no key: nobody
    with pytest.raises(DecodeError, match="does not open"):
        collab_codec.decode_record(data.replace(b"cobot1", b"cobot2"), s)
    picture = Picture("cobot1", "k-1", PICTURE)
    data = collab_codec.encode_record(picture, s)
    assert b"PHN2Zz" not in data and collab_codec.decode_record(data, s) == picture


def test_exchange_deltas_are_sealed():
    s = Sealer(KEY)
    delta = b'P v-1 name "Anna" origin "Spain"'
    give = cm.Give(sender="cobot1", sender_inc=1, to="cobot2", to_inc=1, tid="t1",
                   pid=ANNA.id, epoch=3, delta=delta)
    data = collab_codec.encode(give, s)
    assert b"Anna" not in data and b"Spain" not in data
    assert collab_codec.decode(data, s) == give
    assert collab_codec.decode(data).delta != delta            # without the key: ciphertext


def test_without_a_key_they_travel_as_they_are():
    status = GuideStatus("cobot1", group=(ANNA,))
    data = collab_codec.encode_status(status)
    assert b"Anna" in data and collab_codec.decode_status(data) == status
    # ... and a robot with a key takes none in clear: dropped, counted as unsealed
    with pytest.raises(DecodeError, match="in clear on a keyed team bus") as e:
        collab_codec.decode_status(data, Sealer(KEY))
    assert e.value.reason == "unsealed"


def test_pseudonyms_name_nobody():
    ids = {pseudonym() for _ in range(1000)}
    assert len(ids) == 1000 and all(i.startswith("v-") and len(i) == 18 for i in ids)
    assert all(int(i[2:], 16) >= 0 for i in ids)             # 64 random bits, in hex


def test_after_a_rotation_the_old_key_opens_nothing_sealed_since():
    """A revoked member kept the team key it had: the team rotates it, seals with the new
    one, and opens what the old one sealed until every robot has the new one."""
    old, new = Sealer(KEY), Sealer(b"n" * 32, previous=[KEY])
    status = GuideStatus("cobot1", group=(ANNA,))
    before = collab_codec.encode_status(status, old)           # sealed before the rotation
    after = collab_codec.encode_status(status, new)
    assert collab_codec.decode_status(before, new) == status   # still opened
    assert collab_codec.decode_status(after, new) == status
    with pytest.raises(DecodeError, match="does not open") as e:
        collab_codec.decode_status(after, old)                 # the revoked key: nothing
    assert e.value.reason == "unsealable"


def test_a_member_of_no_reading_kind_reads_no_profile(tmp_path):
    from mrtm.bridge.config import parse_config
    from mrtm.core.errors import ConfigError
    from mrtm.security.identity import make_team
    from mrtm.wire.opener import open_team_bus
    make_team(tmp_path, {"directory": ("agent", ("Directory",)),
                         "cobot1": ("companion", ("Escort",))}, "t")
    files = {"identity_file": str(tmp_path / "directory.id"),
             "roster_file": str(tmp_path / "roster.json")}
    base = {"robot": "directory", "kind": "agent", "team_bus": "udpm://239.255.76.67:7667?ttl=0",
            **files}
    with pytest.raises(ConfigError, match="an agent reads no visitor's data"):
        parse_config({**base, "team_key_file": str(tmp_path / "team.key")})
    assert parse_config(base).team_key_file is None
    with pytest.raises(ConfigError, match="directory is a roster agent: it reads no visitor"):
        open_team_bus("memq://", "directory", str(tmp_path / "team.key"), **files)
    bus = open_team_bus("memq://", "directory", **files)
    try:
        assert bus.sealer is None       # a sealed profile reads empty to it
        sealed = collab_codec.encode_status(GuideStatus("cobot1", group=(ANNA,)), Sealer(KEY))
        (member,) = collab_codec.decode_status(sealed, bus.sealer).group
        assert member.id == ANNA.id and member.name == "" and member.origin == ""
    finally:
        bus.close()
    rotated = parse_config({**base, "kind": "companion", "robot": "cobot1",
                            "identity_file": str(tmp_path / "cobot1.id"),
                            "team_key_file": "team-2.key",
                            "previous_team_key_files": ["team.key"]}, str(tmp_path / "c.yaml"))
    assert rotated.previous_team_key_files == (str(tmp_path / "team.key"),)
