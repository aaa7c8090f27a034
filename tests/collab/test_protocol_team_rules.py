"""Directed tests of what mrtm.collab.team and mrtm.collab.peers add for three or more
guides: the successor rule, re-homing only once every live peer announced the death, by
exactly one survivor, from what any of them knew; a late Commit of the dead taken by nobody;
a second death before the news spread; admissions confirmed once every live peer knows them;
a departure that travels; a guide held dead goes on as a new incarnation; matching over
every guide that answered; a participant that just arrived is not passed on."""
from __future__ import annotations

from mrtm.collab import GIVE, TAKE, Beat, Commit, Context, GuideConfig, Take, choose_transfers
from mrtm.collab.matching import GuideView, choose_moves
from mrtm.collab.peers import Peers
from mrtm.collab.roster import GIVEN, HELD, LEFT, Record
from mrtm.semantic.concepts import Participant
from test_protocol_rules import CFG, Pair

LEASE = CFG.lease


def _team(robots=("c1", "c2", "c3"), groups=None, people=None, topics=None, config=CFG):
    """Guides that know one another's groups (as after their first beats)."""
    groups = groups or {"c1": ("ann", "bob"), "c2": ("kim",), "c3": ()}
    p = Pair(people, topics, config)
    p.world.topics.update({r: frozenset() for r in robots if r not in p.world.topics})
    guides = {r: p.guide(r, admit=groups.get(r, ())) for r in robots}
    for g in guides.values():
        for o in guides.values():
            if o is not g:
                g.learn(o.robot, o.inc, o.roster.holdings())
    return p, guides


def _beats(p, guides, now=None, skip=()):
    """Every live guide beats; every beat reaches its addressee unless its sender or
    receiver is in ``skip``."""
    if now is not None:
        p.now = now
    for g in guides.values():
        g._next_beat = p.now
        g.tick()
    for g in guides.values():
        for m in _sent(g):
            if isinstance(m, Beat) and m.to in guides and g.robot not in skip \
                    and m.to not in skip:
                guides[m.to].handle(m)


def _deliver(guides, rounds=10):
    """Deliver the beats in every outbox, ``rounds`` times (no tick: only what the
    messages cause); with the default, until none is left."""
    for _ in range(rounds):
        sent = [m for g in guides.values() for m in _sent(g) if isinstance(m, Beat)]
        if not sent:
            return
        for m in sent:
            guides[m.to].handle(m)
    assert rounds < 10 or not any(_sent(g) for g in guides.values()), "beats kept flowing"


def _run(p, guides, until, live=None, quiet=()):
    """Time runs to ``until`` a second at a time: the ``live`` guides (default all) tick
    and beat one another; what the ``quiet`` ones send is lost."""
    live = {r: guides[r] for r in (live or guides)}
    while p.now < until:
        p.now = min(until, p.now + 1.0)
        for g in live.values():
            g.tick()
        for g in live.values():
            for m in _sent(g):
                if isinstance(m, Beat) and m.to in live and g.robot not in quiet:
                    live[m.to].handle(m)


def _sent(g):
    """What ``g`` sent since last asked (its outbox, whatever its incarnation now)."""
    box = g._send.__self__
    out = list(box)
    box.clear()
    return out


# -- the successor -----------------------------------------------------------------------

def test_the_successor_is_the_next_live_robot_in_the_ring_of_ids():
    peers = Peers("c2", 1)
    for robot in ("c1", "c3", "c4"):
        peers.add(robot, 1, 0.0)
    assert [peers.successor(r) for r in ("c1", "c2", "c3", "c4")] == ["c2", "c3", "c4", "c1"]
    peers.fence("c3", 1, 0.0)
    assert peers.successor("c3") == "c4" and peers.successor("c2") == "c4"
    peers.fence("c4", 1, 0.0)
    assert peers.successor("c3") == "c1"                  # round the ring
    alone = Peers("c1", 2)
    assert alone.successor("c1") == "c1" and alone.successor("c9") == "c1"


def test_exactly_one_survivor_rehomes_once_every_live_peer_announced_the_death():
    p, g = _team()
    _beats(p, g, 0.0)
    g["c3"].peers.get("c1").heard = 1.0            # c3 heard c1 a second later than c2
    _run(p, g, LEASE + 0.5, live=("c2", "c3"))      # c1 is dead from now on
    assert g["c2"].peers.is_dead("c1", 1) and not g["c3"].peers.is_dead("c1", 1)
    assert "ann" not in g["c2"].roster              # c3 has not announced c1's death yet
    _run(p, g, LEASE + 2.5, live=("c2", "c3"))      # it does
    # c1's successor in the ring is c2: it alone takes c1's group, at epoch + 1
    assert g["c2"].roster.members() == ("ann", "bob", "kim")
    assert g["c2"].roster.record("ann") == Record(2, "c2", 1, HELD)
    assert g["c3"].roster.members() == ()
    assert g["c3"].ledger.get("ann") == (2, "c2", 1)      # and the others know it


def test_a_participant_committed_by_the_dead_to_another_is_rehomed_from_its_word():
    # c1 commits ann to c3 and dies; the Commit is lost. Only c3 knows c1 may have done so
    # (it asked); the successor c2 re-homes ann above that, and c3 never takes the Commit
    p, g = _team()
    g["c3"].handle(Context("c1", 1, "c3", 1, mode=TAKE, holdings=(("ann", 1), ("bob", 1)),
                           rid="x"))                       # no round asked: no Take
    g["c3"]._ask_take("c1", "ann", 1)
    (take,) = p.sent("c3", kind=Take)
    g["c1"].handle(take)
    (commit,) = p.sent("c1", kind=Commit)                  # lost
    assert g["c1"].roster.record("ann") == Record(2, "c3", 1, GIVEN)
    _run(p, g, LEASE + 3, live=("c2", "c3"))
    assert g["c2"].roster.members() == ("ann", "bob", "kim")
    assert g["c2"].roster.epoch("ann") == 2                # above c3's word of epoch 1
    g["c3"].handle(commit)                                 # late, from the fenced c1
    assert "ann" not in g["c3"].roster and g["c3"].fenced_drops == 1


def test_what_only_one_survivor_knew_is_rehomed_by_the_successor():
    # c1 admits eve and dies after only c3 heard its beat: c2 (the successor) learns of eve
    # from c3's announcement of the death
    p, g = _team()
    g["c1"].admit("eve")
    g["c1"].tick()
    for m in p.sent("c1"):
        if m.to == "c3":
            g["c3"].handle(m)
    _run(p, g, LEASE + 3, live=("c2", "c3"))
    assert "eve" in g["c2"].roster and "eve" not in g["c3"].roster


def test_the_successor_dying_before_its_news_spread_leaves_it_to_the_next():
    p, g = _team(robots=("c1", "c2", "c3", "c4"))
    _beats(p, g, 0.0)
    # c1 dies; c2 re-homes its group on the others' word, and dies before its next beat
    _run(p, g, LEASE + 1, live=("c2", "c3", "c4"))
    assert g["c2"].roster.members() == ("ann", "bob", "kim")
    assert g["c3"].ledger.get("ann") == (1, "c1", 1)       # news of it never left c2
    _run(p, g, 2 * LEASE + 6, live=("c3", "c4"))
    # the others knew ann and bob as c1's: c2's successor, c3, takes them, and kim
    assert g["c3"].roster.members() == ("ann", "bob", "kim") and g["c4"].roster.members() == ()
    assert g["c3"].roster.epoch("ann") == 2       # above all the living knew (c2's 2 died)


def test_two_deaths_at_once_are_both_flushed_before_anyone_rehomes():
    p, g = _team(robots=("c1", "c2", "c3", "c4"))
    _beats(p, g, 0.0)
    _run(p, g, LEASE + 3, live=("c3", "c4"))       # c1 and c2 die together
    # c1's successor among the living is c3, and c2's too
    assert g["c3"].roster.members() == ("ann", "bob", "kim") and g["c4"].roster.members() == ()


# -- admissions and departures ---------------------------------------------------------

def test_an_admission_is_confirmed_once_every_live_peer_acknowledged_it():
    p, g = _team()
    g["c1"].admit("eve")                     # beaten to every live peer at once
    assert not g["c1"].confirmed("eve") and g["c1"].pending() == ("eve",)
    assert {m.to for m in g["c1"]._send.__self__ if isinstance(m, Beat)} == {"c2", "c3"}
    _deliver(g, rounds=1)                    # the others take it in and say so at once
    assert not g["c1"].confirmed("eve")
    _deliver(g, rounds=1)                    # their answers
    assert g["c1"].confirmed("eve") and g["c1"].pending() == ()
    _deliver(g)                              # and the exchange of beats stops by itself


def test_an_admission_known_to_nobody_else_is_not_rehomed_nor_confirmed():
    p, g = _team()
    g["c1"].admit("eve")                      # and dies before its next beat
    _run(p, g, LEASE + 3, live=("c2", "c3"))
    assert g["c2"].roster.members() == ("ann", "bob", "kim") and "eve" not in g["c2"].ledger


def test_a_guide_alone_confirms_at_once_and_a_met_guide_counts_until_heard():
    p = Pair()
    c1 = p.guide("c1")
    c1.admit("ann")
    assert c1.confirmed("ann")                 # nobody could re-home her
    c1.meet("c2")                               # a guide met, not heard yet
    c1.admit("bob")
    assert not c1.confirmed("bob")
    p.now = LEASE + 1
    c1.tick()                                   # never answered: forgotten
    assert c1.confirmed("bob") and "c2" not in c1.peers


def test_a_departure_travels_to_every_guide():
    p, g = _team()
    assert g["c1"].dismiss("bob")
    _beats(p, g)
    assert g["c2"].ledger.get("bob") == (2, "", 0) == g["c3"].ledger.get("bob")
    _run(p, g, LEASE + 3, live=("c2", "c3"))
    assert g["c2"].roster.members() == ("ann", "kim")      # bob stays gone


# -- partitions ----------------------------------------------------------------------

def test_a_guide_held_dead_goes_on_as_a_new_incarnation_keeping_its_group():
    p, g = _team()
    _beats(p, g, 0.0)
    g["c1"].admit("eve")                            # and then c1 is cut off
    _run(p, g, LEASE + 3, live=("c2", "c3"))        # taken for dead: its group re-homed
    assert g["c2"].roster.members() == ("ann", "bob", "kim")
    g["c2"]._next_beat = p.now                      # healed: c1 hears it was held dead
    g["c2"].tick()
    (beat,) = [m for m in p.sent("c2") if m.to == "c1"]
    assert ("c1", 1) in beat.dead
    g["c1"].handle(beat)
    assert g["c1"].inc == 2 and "incarnation 2" in g["c1"].log
    # it keeps what nobody else knew, at the next epoch; ann and bob, which c2 re-homed at
    # that epoch too, go to the higher id
    assert g["c1"].roster.record("eve") == Record(2, "c1", 2, HELD)
    assert g["c1"].roster.record("ann") == Record(2, "c2", 1, GIVEN)
    _run(p, g, p.now + 4)
    held = {pid: [r for r in g if pid in g[r].roster] for pid in ("ann", "bob", "kim", "eve")}
    assert held == {"ann": ["c2"], "bob": ["c2"], "kim": ["c2"], "eve": ["c1"]}


def test_a_new_incarnation_keeps_the_tombstones_of_whom_it_gave_and_who_left():
    p, g = _team()
    c1 = g["c1"]
    assert c1.dismiss("bob")                                 # left the tour
    c1.roster._give("ann", c1.roster.epoch("ann") + 1, "c2", 1)   # as a Commit does
    given, left = c1.roster.record("ann"), c1.roster.record("bob")
    assert (given.state, left.state) == (GIVEN, LEFT)
    c1._reincarnate("c2")                                    # held dead by c2
    assert c1.inc == 2 and c1.roster.incarnation == 2
    # a late message of ann's or bob's old hand-over finds them gone, as before
    assert c1.roster.records() == {"ann": given, "bob": left}


def test_a_fenced_incarnation_that_speaks_is_told_it_is_dead_at_most_once_a_beat():
    p, g = _team()
    _beats(p, g, 0.0)
    _run(p, g, LEASE + 3, live=("c2", "c3"))        # c1 cut off: fenced by c2
    c2 = g["c2"]
    assert c2.peers.is_dead("c1", 1)
    _sent(c2)

    def told():
        return [m for m in _sent(c2) if isinstance(m, Beat) and m.to == "c1"
                and ("c1", 1) in m.dead]
    c2._tell_dead("c1", 1)                           # c1#1 spoke (twice in a moment)
    c2._tell_dead("c1", 1)
    assert len(told()) == 1
    first = p.now
    p.now = first + CFG.beat / 2
    c2._tell_dead("c1", 1)
    assert told() == []
    p.now = first + CFG.beat                         # a beat later: told again
    c2._tell_dead("c1", 1)
    assert len(told()) == 1
    c2._tell_dead("c1", 0)                           # an older incarnation: never
    p.now += 2 * CFG.beat
    c2._tell_dead("c1", 0)
    assert told() == [] and not [m for m in _sent(c2) if isinstance(m, Beat)]


def test_an_admission_under_way_as_a_guide_goes_on_as_a_new_incarnation_waits_again():
    p, g = _team()
    _beats(p, g, 0.0)
    _deliver(g)
    c1 = g["c1"]
    c1.admit("eve")                                  # told to c2 and c3, not yet heard
    _sent(c1)
    assert c1.pending() == ("eve",)
    c1._reincarnate("c2")                            # held dead: it goes on as c1#2
    c1.tick()
    # what the peers acknowledged of c1#1 counts nothing for c1#2: eve waits for them
    assert c1.pending() == ("eve",) and not c1.confirmed("eve")
    _beats(p, g, p.now + CFG.beat)
    _deliver(g)
    assert c1.confirmed("eve") and c1.pending() == ()
    assert all(x.ledger.get("eve") == c1.ledger.get("eve") for x in g.values())


# -- matching over every guide that answered -------------------------------------------

def _views():
    people = {"ann": Participant("ann", frozenset({"history"})),
              "bob": Participant("bob", frozenset({"people"})),
              "cy": Participant("cy", frozenset({"research"}))}
    return people, GuideView("c1", frozenset({"research"}),
                             (people["ann"], people["bob"], people["cy"]))


def test_choose_moves_sends_each_participant_to_the_guide_that_serves_it_best():
    from mrtm.semantic.concepts import Content
    contents = {c.id: c for c in (Content("h1", "history", "introduction", "o1"),
                                  Content("h2", "history", "introduction", "o2"),
                                  Content("p1", "people", "introduction", "o3"),
                                  Content("r1", "research", "introduction", "o4"))}
    people, owner = _views()
    c2 = GuideView("c2", frozenset({"history", "people"}), ())
    c3 = GuideView("c3", frozenset({"history"}), ())
    moves = choose_moves("own_knowledge", owner, [c3, c2], contents)
    assert moves == [("ann", "c2"), ("bob", "c2")]          # a tie for ann: lower robot id
    assert choose_transfers("own_knowledge", owner, c3, contents) == ["ann"]
    assert choose_moves("own_knowledge", owner, [c3, c2], contents,
                        stay=frozenset({"ann"})) == [("bob", "c2")]
    assert choose_moves("own_knowledge", owner, [], contents) == []


def test_a_round_asks_every_guide_and_decides_once_over_all_that_answered():
    people = {"ann": Participant("ann", frozenset({"people"})),
              "bob": Participant("bob", frozenset({"people"})),
              "kim": Participant("kim", frozenset({"research"}))}
    topics = {"c1": frozenset({"research"}), "c2": frozenset(), "c3": frozenset({"people"})}
    p, g = _team(groups={"c1": ("ann", "bob", "kim")}, people=people, topics=topics)
    g["c1"].start(["c2", "c3"], GIVE)
    reqs = p.sent("c1")
    assert sorted(r.to for r in reqs) == ["c2", "c3"] and g["c1"].busy()
    for r in reqs:
        g[r.to].handle(r)
    (ctx2,) = p.sent("c2")
    g["c1"].handle(ctx2)
    assert p.sent("c1") == []                # waits for c3
    (ctx3,) = p.sent("c3")
    g["c1"].handle(ctx3)
    gives = p.sent("c1")
    assert sorted((m.pid, m.to) for m in gives) == [("ann", "c3"), ("bob", "c3")]


def test_a_round_decides_at_its_timeout_over_those_that_answered():
    p, g = _team(topics={"c1": frozenset({"research"}), "c2": frozenset({"people"}),
                         "c3": frozenset({"people"})})
    g["c3"].start(["c1", "c2"], TAKE)
    reqs = p.sent("c3")
    g["c1"].handle(next(r for r in reqs if r.to == "c1"))
    g["c3"].handle(p.sent("c1")[0])           # c2 never answers
    assert g["c3"].busy() and p.sent("c3", kind=Take) == []
    p.now = CFG.timeout
    g["c3"].tick()
    assert [t.pid for t in p.sent("c3", kind=Take)] == ["ann"]     # c1 keeps one


def test_with_settle_in_a_participant_that_just_arrived_stays_until_it_heard_more():
    config = GuideConfig(**{**CFG.__dict__, "settle_in": True, "transfer_cost": -5.0})
    p, g = _team(robots=("c1", "c2"), groups={"c1": ("ann", "bob", "kim")}, config=config)
    g["c2"].start("c1", TAKE)
    p.deliver_all(g["c1"], g["c2"])
    arrived = g["c2"].roster.members()
    assert arrived                             # a cost below zero moves everyone it can
    g["c1"].start("c2", TAKE)                  # ... and would move them back at once
    p.deliver_all(g["c1"], g["c2"])
    assert g["c2"].roster.members() == arrived
    p.world.participants[arrived[0]] = Participant(
        arrived[0], p.world.participants[arrived[0]].interests, frozenset({"ar1"}))
    g["c1"].start("c2", TAKE)                  # it heard something: it may move again
    p.deliver_all(g["c1"], g["c2"])
    assert arrived[0] not in g["c2"].roster


# -- what the mutation run of rounds left alive ----------------------------------------

def test_with_settle_in_a_guide_giving_keeps_who_just_arrived():
    config = GuideConfig(**{**CFG.__dict__, "settle_in": True, "transfer_cost": -5.0})
    p, g = _team(robots=("c1", "c2"), groups={"c1": ("ann", "bob", "kim")}, config=config)
    g["c2"].start("c1", TAKE)
    p.deliver_all(g["c1"], g["c2"])
    arrived = g["c2"].roster.members()
    assert arrived
    g["c2"].start("c1", GIVE)                  # would give them back, on old information
    p.deliver_all(g["c1"], g["c2"])
    assert g["c2"].roster.members() == arrived


def test_taking_from_several_owners_each_participant_goes_to_its_best_guide_of_all():
    # ann wants people and architecture: c3 knows both, c1 only people, her owner c2 none
    people = {"ann": Participant("ann", frozenset({"people", "architecture"})),
              "kim": Participant("kim", frozenset({"research"}))}
    topics = {"c1": frozenset({"people", "research"}), "c2": frozenset(),
              "c3": frozenset({"people", "architecture"})}
    config = GuideConfig(**{**CFG.__dict__, "keep_one": False})
    p, g = _team(groups={"c2": ("ann", "kim"), "c3": ()}, people=people, topics=topics,
                 config=config)
    g["c1"].start(["c2", "c3"], TAKE)
    for r in p.sent("c1"):
        g[r.to].handle(r)
    for robot in ("c2", "c3"):
        for ctx in p.sent(robot):
            g["c1"].handle(ctx)
    assert [t.pid for t in p.sent("c1", kind=Take)] == ["kim"]   # ann is c3's to take


def test_a_dead_guides_request_ends_its_round_without_its_answer():
    p, g = _team(topics={"c1": frozenset({"research"}), "c2": frozenset({"people"}),
                         "c3": frozenset({"people"})})
    g["c3"].start(["c1", "c2"], TAKE)
    reqs = {r.to: r for r in p.sent("c3")}
    g["c1"].handle(reqs["c1"])
    g["c3"].handle(p.sent("c1")[0])            # c1 answered; c2 did not yet
    g["c3"]._rounds.forget_peer("c1")           # c1 dies: its answer does not count
    assert g["c3"]._rounds.busy() and p.sent("c3", kind=Take) == []     # c2's request still stands
    g["c3"]._rounds.forget_peer("c2")           # c2 dies too: the round ends, deciding nothing
    assert not g["c3"]._rounds.busy() and p.sent("c3", kind=Take) == []


def test_a_dead_guide_that_never_answered_lets_the_round_decide_over_the_others():
    p, g = _team(topics={"c1": frozenset({"research"}), "c2": frozenset({"people"}),
                         "c3": frozenset({"people"})})
    g["c3"].start(["c1", "c2"], TAKE)
    reqs = {r.to: r for r in p.sent("c3")}
    g["c1"].handle(reqs["c1"])
    g["c3"].handle(p.sent("c1")[0])
    g["c3"]._rounds.forget_peer("c2")           # c2 dies before answering
    assert not g["c3"]._rounds.busy()
    assert [t.pid for t in p.sent("c3", kind=Take)] == ["ann"]    # c1 keeps one
