"""The ledger of who holds each participant: a key is taken only above the one known,
every change bumps the version once, and ``since`` gives exactly what changed after a
version (what a beat carries to a peer that acknowledged it)."""
from mrtm.collab.ledger import LEFT, Ledger


def test_a_new_ledger_knows_nothing_at_version_zero():
    ledger = Ledger()
    assert ledger.version == 0 and len(ledger) == 0
    assert ledger.changed("anna") == 0 and ledger.get("anna") is None
    assert ledger.since(0) == ()


def test_a_key_is_taken_only_above_the_one_known_and_each_change_bumps_the_version_once():
    ledger = Ledger()
    assert ledger.learn("anna", (1, "cobot1", 1)) is True
    assert ledger.version == 1 and ledger.changed("anna") == 1 and "anna" in ledger
    assert ledger.learn("anna", (1, "cobot1", 1)) is False          # the same: nothing new
    assert ledger.learn("anna", (0, "cobot2", 1)) is False          # an older epoch
    assert ledger.version == 1 and ledger.get("anna") == (1, "cobot1", 1)
    assert ledger.learn("bob", (1, "cobot2", 1)) is True
    assert ledger.learn("anna", (1, "cobot2", 1)) is True           # a race at one epoch:
    assert ledger.get("anna") == (1, "cobot2", 1)                   # the higher holder id
    assert ledger.version == 3 and ledger.changed("anna") == 3 and ledger.changed("bob") == 2


def test_since_gives_exactly_what_changed_after_a_version():
    ledger = Ledger()
    ledger.learn("anna", (1, "cobot1", 1))
    ledger.learn("bob", (1, "cobot2", 1))
    ledger.learn("anna", (2, *LEFT))
    assert ledger.since(0) == (("anna", 2, "", 0), ("bob", 1, "cobot2", 1))
    assert ledger.since(2) == (("anna", 2, "", 0),)
    assert ledger.since(3) == ()
    assert ledger.items() == [("anna", (2, "", 0)), ("bob", (1, "cobot2", 1))]
    ledger.forget("anna")
    assert "anna" not in ledger and ledger.changed("anna") == 0 and len(ledger) == 1
    assert ledger.since(0) == (("bob", 1, "cobot2", 1),)
