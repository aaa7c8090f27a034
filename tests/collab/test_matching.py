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


def G(robot, topics, group=()):
    return GuideView(robot, frozenset(topics), tuple(group))


ANN = P("ann", {"architecture", "people"}, {"a1"})


def test_the_paper_strategies_are_registered():
    assert STRATEGIES[:3] == ["interests", "own_knowledge", "others_knowledge"]


def test_interests_counts_matching_topics():
    assert benefit("interests", ANN, G("c1", {"architecture", "people", "research"}),
                   CONTENTS) == 2.0
    assert benefit("interests", ANN, G("c2", {"research"}), CONTENTS) == 0.0


def test_own_knowledge_counts_what_the_participant_has_not_heard():
    # architecture: a1 known by ann -> a2, a3; people: p1, p2; research is not hers
    guide = G("c1", {"architecture", "people", "research"})
    assert benefit("own_knowledge", ANN, guide, CONTENTS) == 4.0
    # the rest of the group having heard it all changes nothing: the planner retells
    # an item to any interested participant who has not heard it
    heard_all = P("bob", {"architecture", "people"}, set(CONTENTS))
    assert benefit("own_knowledge", ANN, G("c1", {"architecture", "people"}, (heard_all,)),
                   CONTENTS) == 4.0
    everything = P("ann", {"architecture", "people"}, set(CONTENTS))
    assert benefit("own_knowledge", everything, guide, CONTENTS) == 0.0
    assert benefit("interests", everything, guide, CONTENTS) == 2.0


def test_others_knowledge_counts_what_the_planner_would_tell_her():
    bob = P("bob", {"research"})
    cid = P("cid", set())
    # alone, or with another keen architecture fan, ann hears the details a2
    assert benefit("others_knowledge", ANN, G("c1", {"architecture", "people"}),
                   CONTENTS) == 4.0
    dan = P("dan", {"architecture"})
    assert benefit("others_knowledge", ANN, G("c1", {"architecture", "people"}, (dan, cid)),
                   CONTENTS) == 4.0
    # in a group of three where she alone wants architecture, the details are not told
    assert benefit("others_knowledge", ANN, G("c1", {"architecture", "people"},
                                              (ANN, bob, cid)), CONTENTS) == 3.0
    # dan has heard a2: he is no longer keen on it, so ann is alone again
    dan_heard = P("dan", {"architecture"}, {"a2"})
    assert benefit("others_knowledge", ANN, G("c1", {"architecture", "people"},
                                              (dan_heard, cid)), CONTENTS) == 3.0
    # own_knowledge ignores the group
    assert benefit("own_knowledge", ANN, G("c1", {"architecture", "people"},
                                           (ANN, bob, cid)), CONTENTS) == 4.0


def test_others_knowledge_follows_the_detail_threshold():
    bob, cid = P("bob", {"research"}), P("cid", set())
    guide = G("c1", {"architecture", "people"}, (ANN, bob, cid))
    assert benefit("others_knowledge", ANN, guide, CONTENTS, detail_threshold=0.3) == 4.0
    assert benefit("others_knowledge", ANN, guide, CONTENTS, detail_threshold=0.5) == 3.0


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


def test_transfer_cost_must_be_exceeded_unless_nothing_is_left():
    ann, bob = P("ann", {"architecture", "people"}), P("bob", {"people"})
    owner = G("c1", {"architecture", "research"}, (ann, bob, P("eve", {"research"})))
    peer = G("c2", {"architecture", "people"})
    # ann: 3 items here, 5 there; bob: nothing here, 2 there; eve: 1 here, none there
    assert gains("own_knowledge", owner, peer, CONTENTS) == {"ann": 2.0, "bob": 2.0,
                                                              "eve": -1.0}
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS) == ["ann", "bob"]
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS,
                            transfer_cost=1.0) == ["ann", "bob"]
    # 2 > 2 is false: ann stays; bob has nothing left here, so he moves whatever the cost
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS,
                            transfer_cost=2.0) == ["bob"]
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS,
                            transfer_cost=100.0) == ["bob"]


def test_each_move_is_scored_against_the_groups_the_earlier_moves_left():
    ann, amy = P("ann", {"architecture"}), P("amy", {"architecture"})
    fans = [P(pid, {"people"}) for pid in ("bob", "cy", "dan")]
    owner = G("c1", {"architecture"}, (ann, amy, *fans))
    peer = G("c2", {"architecture", "people"})
    # as the groups are now, everyone would gain: ann and amy are 2 of 5 (no details a2)
    assert gains("others_knowledge", owner, peer, CONTENTS) == {
        "ann": 1.0, "amy": 1.0, "bob": 2.0, "cy": 2.0, "dan": 2.0}
    # once the people fans have gone, ann and amy are the majority and hear a2 at c1
    assert choose_transfers("others_knowledge", owner, peer, CONTENTS,
                            keep_one=False) == ["bob", "cy", "dan"]


def test_others_knowledge_can_change_the_choice():
    ann = P("ann", {"architecture"})
    owner = G("c1", {"architecture"}, (ann, P("bob", {"people"}), P("eve", {"research"})))
    # the same items are left for ann at both guides: own_knowledge sees no gain ...
    peer = G("c2", {"architecture"}, (P("dan", {"architecture"}),))
    assert gains("own_knowledge", owner, peer, CONTENTS)["ann"] == 0.0
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS) == []
    # ... but only with dan will the details be told to her
    assert gains("others_knowledge", owner, peer, CONTENTS)["ann"] == 1.0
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


# -- the incremental scoring equals the planner's own plans -----------------------------
from hypothesis import given, settings, strategies as st   # noqa: E402

from mrtm.planner import told_items   # noqa: E402

TOPICS = ("architecture", "history", "people")


def _reference_benefit(p, guide, contents, threshold):
    """others_knowledge as its definition reads: the unheard items a plan for the group
    with p in it tells (mrtm.planner.told_items)."""
    group = [q for q in guide.group if q.id != p.id] + [p]
    total = 0
    for topic in p.interests & guide.topics:
        items = [c for c in contents.values() if c.topic == topic]
        told = told_items(topic, group, items, threshold)
        total += sum(1 for c in items if c.id not in p.knowledge and c.id in told)
    return total


def _reference_choice(owner, peer, contents, cost, keep_one, threshold):
    moved, staying, joined = [], list(owner.group), list(peer.group)
    while staying:
        here, there = G(owner.robot, owner.topics, staying), G(peer.robot, peer.topics, joined)
        best = None
        for p in staying:
            now = _reference_benefit(p, here, contents, threshold)
            gain = _reference_benefit(p, there, contents, threshold) - now
            if (gain > cost or (now == 0 and gain > 0)) and (
                    best is None or (-gain, p.id) < (-best[0], best[1].id)):
                best = (gain, p)
        if best is None or (keep_one and len(staying) == 1):
            break
        staying.remove(best[1])
        # the mover replaces the peer's stale view of it: one person, once in a group
        joined = [q for q in joined if q.id != best[1].id] + [best[1]]
        moved.append(best[1].id)
    return moved


@st.composite
def scenes(draw):
    contents = {}
    for place in range(draw(st.integers(1, 5))):
        for topic in draw(st.sets(st.sampled_from(TOPICS), max_size=2)):
            cid = f"c{len(contents)}"
            contents[cid] = Content(cid, topic, "introduction", f"o{place}")
            for _ in range(draw(st.integers(0, 2))):
                did = f"c{len(contents)}"
                contents[did] = Content(did, topic, "details", f"o{place}")
    ids = sorted(contents)

    def person(pid):
        return P(pid, draw(st.sets(st.sampled_from(TOPICS), max_size=3)),
                 draw(st.sets(st.sampled_from(ids), max_size=len(ids))) if ids else ())
    owner = [person(f"a{i}") for i in range(draw(st.integers(1, 6)))]
    peer = [person(f"b{i}") for i in range(draw(st.integers(0, 5)))]
    if draw(st.booleans()) and owner:         # a stale view: the peer shows one of ours
        peer.append(person(owner[0].id))
    return (contents, G("c1", draw(st.sets(st.sampled_from(TOPICS))), owner),
            G("c2", draw(st.sets(st.sampled_from(TOPICS))), peer),
            draw(st.sampled_from([0.0, 0.3, 0.5, 1.0])), draw(st.sampled_from([0.0, 1.0])),
            draw(st.booleans()))


@settings(max_examples=300, deadline=None)
@given(scenes())
def test_others_knowledge_scores_as_the_planner_plans(scene):
    contents, owner, peer, threshold, cost, keep_one = scene
    for guide in (owner, peer):
        for p in owner.group + peer.group:
            assert benefit("others_knowledge", p, guide, contents,
                           detail_threshold=threshold) == \
                _reference_benefit(p, guide, contents, threshold)
    assert choose_transfers("others_knowledge", owner, peer, contents, transfer_cost=cost,
                            keep_one=keep_one, detail_threshold=threshold) == \
        _reference_choice(owner, peer, contents, cost, keep_one, threshold)


def test_a_participant_twice_in_one_group_is_refused():
    with pytest.raises(BadArguments, match="twice"):
        choose_transfers("others_knowledge", G("c1", {"people"}, (ANN, ANN)),
                         G("c2", {"people"}), CONTENTS)


def test_own_knowledge_by_the_papers_rule_leaves_out_what_either_guide_covered():
    # ann knows a1; c1 has told a2 on its tours, c2 has told p1: of architecture and
    # people only a3 and p2 are known to none of the three parties
    c1 = GuideView("c1", frozenset({"architecture", "people"}), (ANN,), frozenset({"a2"}))
    c2 = GuideView("c2", frozenset({"people", "research"}), (), frozenset({"p1", "r1"}))
    assert gains("own_knowledge_paper", c1, c2, CONTENTS) == {"ann": 1.0 - 2.0}
    # our own knowledge counts what ann has not heard, whoever told it: a2 a3 p1 p2 / p1 p2
    assert gains("own_knowledge", c1, c2, CONTENTS) == {"ann": 2.0 - 4.0}
    # alone, a guide's score leaves out only what it covered itself
    assert benefit("own_knowledge_paper", ANN, c1, CONTENTS) == 3.0      # a3, p1, p2
    assert benefit("own_knowledge_paper", ANN, c2, CONTENTS) == 1.0      # p2
    # once c2 has covered people too, c1 gains nothing for ann by c2's leaving p2 to it
    c2_all = GuideView("c2", c2.topics, (), frozenset({"p1", "p2"}))
    bob = P("bob", {"people"})
    owner = GuideView("c2", c2.topics, (bob,), c2_all.covered)
    taker = GuideView("c1", c1.topics, (), frozenset({"a2"}))
    # bob: people items known to none: none (c2 covered p1 p2) -> 0 at both: stays
    assert choose_transfers("own_knowledge_paper", owner, taker, CONTENTS, keep_one=False) == []
    assert choose_transfers("own_knowledge", owner, taker, CONTENTS, keep_one=False) == []
