"""Matching (§5.3.3): hand-computed examples for each strategy and the transfer choice."""
import pytest

from mrtm.collab.matching import STRATEGIES, GuideView, benefit, choose_transfers, gains
from mrtm.core.errors import BadArguments
from mrtm.semantic.concepts import Content, Participant


def C(cid, topic, level="introduction"):
    return Content(cid, topic, level, "office1")


CONTENTS = {c.id: c for c in [
    C("a1", "architecture"), C("a2", "architecture", "details"), C("a3", "architecture"),
    C("p1", "people"), C("p2", "people"),
    C("r1", "research"),
]}


def P(pid, interests=(), knowledge=()):
    return Participant(pid, frozenset(interests), frozenset(knowledge))


def G(robot, topics, provided=(), group=()):
    return GuideView(robot, frozenset(topics), frozenset(provided), tuple(group))


ANN = P("ann", {"architecture", "people"}, {"a1"})


def test_strategies_tuple():
    assert STRATEGIES == ("interests", "own_knowledge", "others_knowledge")


def test_interests_counts_matching_topics():
    assert benefit("interests", ANN, G("c1", {"architecture", "people", "research"}),
                   CONTENTS) == 2.0
    assert benefit("interests", ANN, G("c2", {"research"}), CONTENTS) == 0.0


def test_own_knowledge_removes_participant_and_guide_knowledge():
    # architecture: a1 known by ann, a2 provided by the guide -> a3 left; people: p1, p2
    guide = G("c1", {"architecture", "people"}, provided={"a2"})
    assert benefit("own_knowledge", ANN, guide, CONTENTS) == 3.0
    # a guide that already told everything on people and architecture gives nothing
    spent = G("c2", {"architecture", "people"}, provided={"a2", "a3", "p1", "p2"})
    assert benefit("own_knowledge", ANN, spent, CONTENTS) == 0.0
    assert benefit("interests", ANN, spent, CONTENTS) == 2.0


def test_others_knowledge_removes_rest_of_group_but_not_self():
    bob = P("bob", {"research"}, {"p1", "r1"})
    cid = P("cid", set(), {"a3"})
    guide = G("c1", {"architecture", "people"}, provided={"a2"}, group=(ANN, bob, cid))
    # own: a3, p1, p2 -> 3; others: minus p1 (bob) and a3 (cid) -> p2 only
    assert benefit("own_knowledge", ANN, guide, CONTENTS) == 3.0
    assert benefit("others_knowledge", ANN, guide, CONTENTS) == 1.0
    # ann's own knowledge is not "the rest of the group": same as without her in it
    alone = G("c1", {"architecture", "people"}, provided={"a2"}, group=(ANN,))
    assert benefit("others_knowledge", ANN, alone, CONTENTS) == 3.0


def test_unknown_strategy():
    with pytest.raises(BadArguments):
        benefit("luck", ANN, G("c1", set()), CONTENTS)
    with pytest.raises(BadArguments):
        choose_transfers("luck", G("c1", set()), G("c2", set()), CONTENTS)


def _pair():
    ann = P("ann", {"architecture"})
    bob = P("bob", {"people"})
    eve = P("eve", {"research"})
    owner = G("c1", {"research"}, group=(ann, bob, eve))
    peer = G("c2", {"architecture", "people"}, group=(P("zed", {"people"}),))
    return owner, peer


def test_choose_transfers_interests():
    owner, peer = _pair()
    assert gains("interests", owner, peer, CONTENTS) == {"ann": 1.0, "bob": 1.0, "eve": -1.0}
    assert choose_transfers("interests", owner, peer, CONTENTS) == ["ann", "bob"]
    # ties stay: the reverse direction moves nobody with equal scores
    assert choose_transfers("interests", peer, peer, CONTENTS) == []


def test_transfer_cost_must_be_exceeded():
    owner, peer = _pair()
    # own_knowledge gains: ann 3 (a1..a3), bob 2 (p1, p2)
    assert gains("own_knowledge", owner, peer, CONTENTS) == {"ann": 3.0, "bob": 2.0,
                                                              "eve": -1.0}
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS) == ["ann", "bob"]
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS,
                            transfer_cost=2.0) == ["ann"]   # 2 > 2 is false: bob stays
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS, transfer_cost=3.0) == []


def test_others_knowledge_can_change_the_choice():
    owner, _ = _pair()
    # zed has heard all of people at the peer: bob gains nothing there any more
    peer = G("c2", {"architecture", "people"}, group=(P("zed", {"people"}, {"p1", "p2"}),))
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS) == ["ann", "bob"]
    assert choose_transfers("others_knowledge", owner, peer, CONTENTS) == ["ann"]


def test_owner_keeps_one_participant():
    ann, bob = P("ann", {"architecture"}), P("bob", {"architecture"}, {"a1"})
    owner = G("c1", set(), group=(ann, bob))
    peer = G("c2", {"architecture"})
    # gains: ann 3, bob 2: bob (smallest gain) stays
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS) == ["ann"]
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS,
                            keep_one=False) == ["ann", "bob"]
    # equal gains: the largest id stays, order is by id
    owner2 = G("c1", set(), group=(P("b", {"research"}),
                                    P("a", {"research"})))
    assert choose_transfers("interests", owner2, G("c2", {"research"}), CONTENTS) == ["a"]
    assert choose_transfers("interests", G("c1", set()), peer, CONTENTS) == []


def test_collab_imports_neither_rospy_nor_lcm():
    import subprocess
    import sys
    code = ("import sys, mrtm.collab; bad = [m for m in ('rospy', 'lcm') if m in sys.modules];"
            "sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
