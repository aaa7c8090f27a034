"""Matching (§5.3.3): hand-computed examples for each strategy and the transfer choice."""
import pytest

from mrtm.collab.matching import (STRATEGIES, GuideView, Strategy, benefit, choose_transfers,
                                  fixed_scorer, gains, register, strategy, unregister)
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


# -- what the mutation run left alive --------------------------------------------------

def test_a_topic_without_content_gives_nothing():
    who = P("zed", {"sculpture", "people"})
    for name in ("own_knowledge", "others_knowledge", "own_knowledge_paper"):
        assert benefit(name, who, G("c1", {"sculpture", "people"}), CONTENTS) == 2.0


def test_every_shared_topic_counts_even_after_one_heard_in_full():
    topics = [f"t{i}" for i in range(9)]
    contents = {f"{t}-{k}": C(f"{t}-{k}", t) for t in topics for k in range(2)}
    heard = {f"t{i}-{k}" for i in range(6) for k in range(2)}      # t0..t5 heard in full
    who = P("yu", set(topics), heard)
    for name in ("own_knowledge", "others_knowledge"):
        assert benefit(name, who, G("c1", set(topics)), contents) == 6.0   # t6..t8


def test_an_unknown_strategy_is_named():
    with pytest.raises(BadArguments, match=r"^unknown matching strategy 'luck'; one of "
                                           r"interests, own_knowledge, others_knowledge, "
                                           r"own_knowledge_paper$"):
        choose_transfers("luck", G("c1", ()), G("c2", ()), CONTENTS)


def test_interests_count_topics_not_items():
    # the peer's topic has three items for ann, the owner's one: by interests, a tie
    who = P("ann", {"architecture", "research"})
    owner, peer = G("c1", {"research"}, [who, P("bo")]), G("c2", {"architecture"})
    assert choose_transfers("interests", owner, peer, CONTENTS) == []
    assert choose_transfers("own_knowledge", owner, peer, CONTENTS) == ["ann"]


def test_with_nothing_left_at_its_guide_a_participant_moves_whatever_the_cost():
    who = P("ann", {"people"})
    owner, peer = G("c1", {"research"}, [who, P("bo")]), G("c2", {"people"})
    for name in STRATEGIES[:3]:         # gain 1 (a topic; two items for the others)
        assert choose_transfers(name, owner, peer, CONTENTS, transfer_cost=50) == \
            ["ann"], name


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


def test_a_mover_replaces_the_peers_stale_view_of_it():
    # details at two stops; ann and bob heard those at o3, cy those at o1; the peer's view
    # of ann is stale (she had heard nothing). Once ann and bob have moved, c2's group is
    # them: at o3 only cy is keen, short of half a group of three, so cy gains nothing by
    # moving. Counting the stale ann as well (a found bug) made o3 told there and moved cy.
    d = {"d1": Content("d1", "architecture", "details", "o1"),
         "d3": Content("d3", "architecture", "details", "o3")}
    arch = {"architecture"}
    owner = G("c1", arch, [P("ann", arch, {"d3"}), P("bob", arch, {"d3"}),
                           P("cy", arch, {"d1"}), P("dan"), P("eve")])
    peer = G("c2", arch, [P("ann", arch)])
    assert choose_transfers("others_knowledge", owner, peer, d, keep_one=False,
                            detail_threshold=0.5) == ["ann", "bob"]


def test_a_visitor_leaving_lowers_the_keen_count_of_every_stop_they_were_keen_on():
    # ann and bob have heard nothing of two topics detailed at one stop; the guides speak
    # architecture only, and with a threshold of 1 a stop's details need the whole group.
    # Once ann has moved, bob alone at c1 is two thirds of no group: c1 tells him no
    # details, c2 (ann and bob, both keen) does, so he follows.
    d = {"c0": C("c0", "architecture"), "c1": Content("c1", "architecture", "details", "o0"),
         "c2": C("c2", "history"), "c3": Content("c3", "history", "details", "o0")}
    both = {"architecture", "history"}
    owner = G("c1", {"architecture"}, [P("ann", both), P("bob", both), P("cy")])
    assert choose_transfers("others_knowledge", owner, G("c2", {"architecture"}), d,
                            keep_one=False, detail_threshold=1.0) == ["ann", "bob"]


def test_after_a_mover_replaced_its_stale_view_a_second_keen_visitor_counts_once():
    # c2's view of ann is as she is; with a threshold of 1, bob joining ann makes the stop
    # told only if ann is counted once, not zero times (nor twice)
    d = {"p0": C("p0", "people"), "p1": Content("p1", "people", "details", "o0"),
         "h1": C("h1", "history")}
    both = {"people", "history"}
    owner = G("c1", {"history"}, [P("ann", both), P("bob", both), P("cy")])
    peer = G("c2", {"people"}, [P("ann", both)])
    assert choose_transfers("others_knowledge", owner, peer, d, keep_one=False,
                            detail_threshold=1.0) == ["ann", "bob"]


def test_a_stale_view_without_interests_hides_nothing_the_mover_would_hear():
    # c2 saw ann before she gave her interests: she would still hear the details there
    d = {"a1": C("a1", "architecture"), "a2": Content("a2", "architecture", "details", "o1"),
         "h1": C("h1", "history")}
    owner = G("c1", {"history"}, [P("ann", {"architecture", "history"}), P("bob")])
    peer = G("c2", {"architecture"}, [P("ann")])
    assert gains("others_knowledge", owner, peer, d, detail_threshold=0.5) == \
        {"ann": 1.0, "bob": 0.0}


# -- the registry ------------------------------------------------------------------------

def _c1_topics(p, guide, model):
    """A toy strategy: at c1, the items of its topics (from the model); elsewhere none."""
    return sum(len(model.items.get(t, ())) for t in guide.topics) if guide.robot == "c1" \
        else 0


@pytest.fixture
def toy():
    s = register(Strategy("toy", "Toy", fixed_scorer(_c1_topics), exchange="start"))
    yield s
    unregister("toy")


def test_a_registered_strategy_is_named_scored_and_chosen_by(toy):
    assert STRATEGIES[-1] == "toy" and strategy("toy") is toy
    assert benefit("toy", ANN, G("c1", {"architecture", "people"}), CONTENTS) == 5.0
    assert benefit("toy", ANN, G("c2", {"architecture"}), CONTENTS) == 0.0
    owner, peer = G("c2", {"people"}, [ANN, P("bob")]), G("c1", {"research"})
    assert gains("toy", owner, peer, CONTENTS) == {"ann": 1.0, "bob": 1.0}
    assert choose_transfers("toy", owner, peer, CONTENTS) == ["ann"]


def test_registering_a_name_again_replaces_it_in_place(toy):
    again = register(Strategy("toy", "Toy again", fixed_scorer(_c1_topics)))
    assert STRATEGIES.count("toy") == 1 and STRATEGIES[-1] == "toy"
    assert strategy("toy") is again and strategy("toy").exchange == "floor"


def test_unregistering_forgets_the_name():
    register(Strategy("brief", "Brief", fixed_scorer(_c1_topics)))
    unregister("brief")
    assert "brief" not in STRATEGIES
    with pytest.raises(BadArguments, match="unknown matching strategy 'brief'"):
        strategy("brief")
    unregister("brief")                      # unknown: nothing to do
    assert STRATEGIES[:3] == ["interests", "own_knowledge", "others_knowledge"]


def test_a_strategy_exchanges_at_a_start_or_on_a_floor():
    assert Strategy("s", "S", fixed_scorer(_c1_topics), exchange="start").exchange == "start"
    with pytest.raises(ValueError, match=r"^strategy s: exchange is one of "
                                         r"\('start', 'floor'\)$"):
        Strategy("s", "S", fixed_scorer(_c1_topics), exchange="hourly")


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
