"""One guide's view of the others (mrtm.collab.peers): what it fences and when, what a
peer's announce acknowledges, which deaths it retires and who re-homes a dead guide's
participants."""
from mrtm.collab.peers import Peers


def _peers():
    peers = Peers("cobot1", 3)
    peers.add("cobot2", 5, now=10.0)
    peers.add("cobot3", 2, now=11.0)
    return peers


def test_a_fenced_incarnation_keeps_when_it_was_first_fenced():
    peers = _peers()
    peers.fence("cobot2", 5, now=20.0)
    peers.fence("cobot2", 5, now=30.0)
    assert peers.fenced == {("cobot2", 5): 20.0}
    assert peers.is_dead("cobot2", 5) and not peers.get("cobot2").alive
    # one never heard is held dead from then on, heard then
    peers.fence("cobot4", 1, now=40.0)
    four = peers.get("cobot4")
    assert four.dead == {1} and four.heard == 40.0 and four.inc == 1
    # an older incarnation of our own is announced, with no peer for it
    peers.fence("cobot1", 2, now=41.0)
    assert ("cobot1", 2) in peers.fenced and peers.get("cobot1") is None


def test_a_revived_incarnation_is_no_longer_fenced():
    peers = _peers()
    peers.fence("cobot2", 5, now=20.0)
    peers.revive("cobot2", 5)
    assert peers.fenced == {} and peers.get("cobot2").alive


def test_dropping_a_robot_never_heard_forgets_it_and_an_unknown_one_is_no_error():
    peers = _peers()
    peers.drop("cobot3")
    peers.drop("nobody")
    assert "cobot3" not in peers and [r for r, _ in peers.items()] == ["cobot2"]


def test_a_peer_acknowledges_a_death_it_announced_or_its_own_older_incarnation():
    peers = _peers()
    two = peers.get("cobot2")
    assert peers.acked_death("cobot2", two, ("cobot2", 4))        # superseded by itself
    assert not peers.acked_death("cobot2", two, ("cobot2", 5))    # its own current one
    assert not peers.acked_death("cobot2", two, ("cobot3", 1))
    two.deaths.add(("cobot3", 1))
    assert peers.acked_death("cobot2", two, ("cobot3", 1))


def test_a_death_is_retired_once_flushed_and_announced_by_no_live_peer():
    peers = _peers()
    peers.fence("cobot3", 2, now=20.0)            # cobot3 dead; cobot2 the only live peer
    two = peers.get("cobot2")
    peers.retire()
    assert ("cobot3", 2) in peers.fenced          # not flushed: cobot2 has not announced it
    two.deaths.add(("cobot3", 2))
    two.announcing = frozenset({("cobot3", 2)})
    peers.retire()
    assert ("cobot3", 2) in peers.fenced          # flushed, but cobot2 still announces it
    two.announcing = frozenset()
    peers.retire()
    assert peers.fenced == {}


def test_the_first_live_robot_after_the_dead_one_re_homes_its_participants():
    peers = _peers()
    assert peers.successor("cobot2") == "cobot3"
    peers.fence("cobot3", 2, now=20.0)
    assert peers.successor("cobot2") == "cobot1"      # wraps round, past the dead
    peers.fence("cobot2", 5, now=21.0)
    assert peers.successor("cobot1") == "cobot1"      # alone: its own newer incarnation
