"""The ring of robot ids (mrtm.core.ring): the exchange's successor and the locator's pick
for a re-booked task are the same robot."""
from hypothesis import given, strategies as st

from announces import announce, registry
from mrtm.collab.peers import Peers
from mrtm.core import ring
from mrtm.core.locator import Locator
from mrtm.core.registry import Position

ROBOTS = [f"cobot{i}" for i in range(1, 7)]


def test_the_ring_starts_after_the_robot_and_wraps_round():
    assert ring.after(["cobot3", "cobot1", "cobot2", "cobot4"], "cobot2") == \
        ["cobot3", "cobot4", "cobot1"]
    assert ring.after(["cobot1", "cobot3"], "cobot3") == ["cobot1"]
    assert ring.after(["cobot1", "cobot3"], "cobot2") == ["cobot3", "cobot1"]
    assert ring.after(["cobot1"], "cobot1") == [] and ring.after([], "cobot1") == []


@given(st.sets(st.sampled_from(ROBOTS), min_size=2), st.data())
def test_a_dead_guides_tour_is_booked_again_where_its_group_is_rehomed(live, data):
    """Every live guide is free and sees the same team: the tour booked again by Tank's
    keeper goes to the guide that re-homes the dead guide's participants."""
    dead = data.draw(st.sampled_from(sorted(live)))
    survivors = live - {dead}
    me = data.draw(st.sampled_from(sorted(survivors)))
    peers = Peers(me, 1)
    for r in survivors - {me}:
        peers.add(r, 1, 0.0)
    peers.add(dead, 1, 0.0)
    peers.fence(dead, 1, 0.0)
    reg = registry()
    for seq, r in enumerate(sorted(survivors)):
        reg.update(announce(r, "cobot", ("TourGuide",), True, Position(), seq, 5.0), 0.0)
    tank = Locator(reg, "tank", {"Speech"})
    assert tank.candidates("TourGuide", "startTour", 1.0, after=dead)[0] == \
        peers.successor(dead)
