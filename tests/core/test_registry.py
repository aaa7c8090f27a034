import logging

import pytest
from hypothesis import given, strategies as st

from mrtm import catalogue
from announces import announce, registry
from mrtm.core.registry import Announce, Position, Registry
from mrtm.wire import codec

HERE = Position("Office-7001", 7, 8.0, 4.0)


def ann(robot="cobot1", seq=1, lease=3.0, provides=("Escort", "Navigation"), available=True,
        **kw):
    a = announce(robot, "cobot", provides, available, HERE, seq, lease)
    if kw:
        a = Announce(**{**a.__dict__, **kw})
    return a


def test_announce_is_frozen_and_normalised():
    a = Announce("tank", "tank", ["Speech"], True, Position(), 0, 2.0, {"Speech.say": "x"})
    assert a.provides == frozenset({"Speech"})
    with pytest.raises(TypeError):
        a.fingerprints["Speech.say"] = "y"
    with pytest.raises(AttributeError):
        a.seq = 3
    with pytest.raises(ValueError):
        Announce("tank", "tank", [], True, Position(), 0, 0.0)
    assert hash(a) == hash(Announce("tank", "tank", ["Speech"], True, Position(), 0, 2.0))


def test_an_announce_of_this_build_is_no_drift():
    a = ann(provides=("Escort",))
    assert set(a.fingerprints) == {"Escort.escort", "Escort.cancelTask"}
    assert a.catalogue_fingerprint == catalogue.catalogue_fingerprint()
    reg = registry()
    reg.update(a, 0.0)
    assert reg.mismatches("cobot1") == []


def test_update_accepts_new_and_newer_ignores_stale_and_duplicate():
    reg = registry()
    assert reg.update(ann(seq=5), now=0.0)
    assert not reg.update(ann(seq=5, available=False), now=0.5)
    assert not reg.update(ann(seq=4, available=False), now=0.6)
    assert reg.entries(1.0)[0].announce.available is True
    assert reg.update(ann(seq=6, available=False), now=1.0)
    assert reg.entries(1.0)[0].announce.available is False


def test_each_accepted_announce_renews_the_lease():
    reg = registry()
    reg.update(ann(seq=1, lease=3.0), 0.0)
    reg.update(ann(seq=2, lease=3.0), 2.0)
    assert reg.lease_left("cobot1", 4.0) == pytest.approx(1.0)
    assert reg.expire(4.9) == []
    assert reg.expire(5.0) == ["cobot1"]
    assert reg.entries(5.0) == [] and reg.lease_left("cobot1", 5.0) == 0.0


def test_expire_returns_only_the_silent_robots():
    reg = registry()
    reg.update(ann("cobot1", lease=1.0), 0.0)
    reg.update(ann("cobot2", lease=5.0), 0.0)
    reg.update(ann("tank", lease=1.0, provides=("Speech",)), 0.5)
    assert reg.expire(1.2) == ["cobot1"]
    assert [e.robot_id for e in reg.entries(1.2)] == ["cobot2", "tank"]


def test_expired_entry_is_invisible_even_before_expire_runs():
    reg = registry()
    reg.update(ann(lease=1.0), 0.0)
    assert reg.entries(1.0) == [] and reg.get("cobot1", 1.0) is None
    assert reg.providers_of("Escort", "escort", 1.0) == []


def test_restarted_robot_with_lower_seq_is_accepted_once_its_entry_expired():
    reg = registry()
    reg.update(ann(seq=900, lease=2.0), 0.0)
    assert not reg.update(ann(seq=0, lease=2.0), 1.0)      # still live: looks stale
    assert reg.update(ann(seq=1, lease=2.0), 2.5)          # lease over, not yet expired
    assert reg.entries(2.5)[0].announce.seq == 1
    reg.expire(10.0)
    assert reg.update(ann(seq=0), 10.0)                      # after expire() too


@given(st.lists(st.tuples(st.integers(0, 20), st.floats(0, 0.5)), max_size=40))
def test_seq_never_goes_back_while_the_entry_lives(events):
    reg = registry()
    now, best = 0.0, None
    for seq, dt in events:
        now += dt
        accepted = reg.update(ann(seq=seq, lease=100.0), now)
        assert accepted == (best is None or seq > best)
        best = seq if accepted else best
        assert reg.entries(now)[0].announce.seq == best


def test_providers_of_filters_by_interface_and_sorts_by_id():
    reg = registry()
    reg.update(ann("cobot2"), 0.0)
    reg.update(ann("cobot1"), 0.0)
    reg.update(ann("tank", provides=("Speech",)), 0.0)
    assert [a.robot_id for a in reg.providers_of("Escort", "escort", 1.0)] == ["cobot1", "cobot2"]
    assert [a.robot_id for a in reg.providers_of("Speech", "say", 1.0)] == ["tank"]
    assert reg.providers_of("Directory", "people2office", 1.0) == []


def test_drift_is_reported_per_method_and_never_offered():
    reg = registry()
    fps = codec.wire_fingerprints(["Escort", "Navigation"])
    fps["Escort.escort"] = "0123456789abcdef"          # built from another catalogue
    fps["Escort.rebook"] = "fedcba9876543210"          # a method we do not know
    reg.update(ann("cobot2", fingerprints=fps, catalogue_fingerprint="other"), 0.0)
    reg.update(ann("cobot1"), 0.0)
    assert reg.mismatches("cobot2") == ["Escort.escort", "Escort.rebook"]
    assert reg.mismatches("cobot1") == [] and reg.mismatches("nobody") == []
    assert [a.robot_id for a in reg.providers_of("Escort", "escort", 1.0)] == ["cobot1"]
    assert [a.robot_id for a in reg.providers_of("Escort", "cancelTask", 1.0)] == \
        ["cobot1", "cobot2"]
    assert reg.entries(1.0)[1].mismatches == ("Escort.escort", "Escort.rebook")


def test_missing_fingerprint_counts_as_drift():
    reg = registry()
    reg.update(Announce("old", "cobot", {"Speech"}, True, HERE, 1, 3.0), 0.0)
    assert reg.mismatches("old") == ["Speech.say"]
    assert reg.providers_of("Speech", "say", 0.0) == []


def test_injected_local_catalogue():
    reg = Registry(local={"Speech.say": "aaaa"})
    reg.update(Announce("tank", "tank", {"Speech"}, True, HERE, 1, 3.0, {"Speech.say": "aaaa"}),
               0.0)
    assert reg.mismatches("tank") == []


def test_remove_and_entry_fields():
    reg = registry()
    reg.update(ann(lease=4.0), 1.0)
    e = reg.get("cobot1", 2.0)
    assert e.received == 1.0 and e.lease_left(2.0) == pytest.approx(3.0)
    assert e.announce.position.place == "Office-7001"
    assert reg.remove("cobot1") and not reg.remove("cobot1")


def test_compact_announce_relies_on_the_catalogue_fingerprint():
    reg = registry()
    # what a lighter client may send: no per-method fingerprints, only the catalogue's
    a = Announce("cobot1", "cobot", {"Escort"}, True, HERE, 1, 3.0, {},
                 catalogue.catalogue_fingerprint())
    reg.update(a, 0.0)
    assert reg.mismatches("cobot1") == []
    other = Announce("cobot2", "cobot", {"Escort"}, True, HERE, 1, 3.0, {}, "feedfacefeedface")
    reg.update(other, 0.0)
    assert reg.mismatches("cobot2") == ["Escort.cancelTask", "Escort.escort"]
    assert [x.robot_id for x in reg.providers_of("Escort", "escort", 1.0)] == ["cobot1"]


def test_bad_announces_are_refused_by_name():
    with pytest.raises(ValueError, match="^announce without a robot id$"):
        Announce("", "tank", [], True, Position(), 0, 1.0)
    with pytest.raises(ValueError, match="^announce of tank: lease must be positive$"):
        Announce("tank", "tank", [], True, Position(), 0, -1.0)


def test_lease_left_is_never_negative():
    reg = registry()
    reg.update(ann(lease=2.0), 1.0)
    e = reg.get("cobot1", 1.5)
    assert e.lease_left(3.0) == 0.0 and e.lease_left(10.0) == 0.0


def test_an_announce_at_the_instant_its_entry_expires_starts_afresh():
    reg = registry()
    reg.update(ann(seq=9, lease=2.0), 0.0)
    assert reg.update(ann(seq=1, lease=2.0), 2.0)            # expired at 2.0: a restart


def test_the_catalogue_fingerprint_compared_with_can_be_given():
    reg = Registry(codec.wire_fingerprints(), local_catalogue="abcd")
    reg.update(Announce("c1", "cobot", {"Escort"}, True, HERE, 1, 3.0, {}, "abcd"), 0.0)
    reg.update(Announce("c2", "cobot", {"Escort"}, True, HERE, 1, 3.0, {},
                        catalogue.catalogue_fingerprint()), 0.0)
    assert reg.mismatches("c1") == [] and reg.mismatches("c2") == [
        "Escort.cancelTask", "Escort.escort"]


def test_a_method_we_do_not_know_counts_by_its_interface():
    reg = registry()
    fps = {**codec.wire_fingerprints(["Speech"]), "Speech.say.loud": "0123"}
    reg.update(Announce("tank", "tank", {"Speech"}, True, HERE, 1, 3.0, fps), 0.0)
    assert reg.mismatches("tank") == ["Speech.say.loud"]


def test_joining_and_drift_are_logged_once_per_change(caplog):
    caplog.set_level(logging.INFO, logger="mrtm.core.registry")
    reg = registry()
    fps = {**codec.wire_fingerprints(["Speech"]), "Speech.say": "other"}
    for seq in (1, 2):
        reg.update(Announce("tank", "tank", {"Speech"}, True, HERE, seq, 3.0, fps), 0.0)
    reg.update(ann("cobot1", seq=1), 0.0)
    lines = [r.getMessage() for r in caplog.records]
    assert lines == ["robot tank was built from a different catalogue; not calling Speech.say",
                     "robot tank joined (tank)", "robot cobot1 joined (cobot)"]


def test_a_compact_announce_keeps_the_drift_its_robots_last_full_one_showed():
    reg = registry()
    fps = codec.wire_fingerprints(["Escort", "Navigation"])
    fps["Escort.escort"] = "0123456789abcdef"          # built from another catalogue
    reg.update(ann("cobot2", seq=1, fingerprints=fps, catalogue_fingerprint="other"), 0.0)
    assert reg.mismatches("cobot2") == ["Escort.escort"]
    reg.update(ann("cobot2", seq=2, fingerprints={}, catalogue_fingerprint="other"), 0.5)
    assert reg.mismatches("cobot2") == ["Escort.escort"]          # not every method
    # of yet another catalogue, compact: nothing known of it, every method drifted
    reg.update(ann("cobot2", seq=3, fingerprints={}, catalogue_fingerprint="newer"), 1.0)
    assert len(reg.mismatches("cobot2")) == len(codec.wire_fingerprints(["Escort",
                                                                         "Navigation"]))
    # compact, of our own catalogue: no drift
    reg.update(ann("cobot1", fingerprints={}), 0.0)
    assert reg.mismatches("cobot1") == []
