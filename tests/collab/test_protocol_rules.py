"""One directed test per rule that mrtm.collab.protocol documents, each built from the
messages that would break it: a Commit for an old incarnation, a Take for a stale epoch,
an Accept after the timeout, a Context nobody asked for, messages of a superseded
incarnation, ``owner_of`` reporting disagreement, re-homing what was committed or offered
to a dead guide, and the argument checks."""
from __future__ import annotations

import pytest

from mrtm.collab import (GIVE, TAKE, Accept, Ack, Beat, Commit, Context, ContextRequest, Give,
                         Guide, GuideConfig, Message, Refuse, Roster, Take, owner_of)
from mrtm.collab.roster import GIVEN, HELD, LEFT, Record
from mrtm.core.errors import BadArguments
from collab_sim import CONTENTS, Ctx, World
from mrtm.semantic.concepts import Content, Participant

CFG = GuideConfig(strategy="interests", timeout=4.0, retry=1.0, beat=1.0, lease=8.0)


class Pair:
    """Guides on a manual clock; what each sends is kept in its own outbox."""

    def __init__(self, people=None, topics=None, config=CFG, contents=CONTENTS):
        self.now = 0.0
        self.contents = contents
        self.people = people or {
            "ann": Participant("ann", frozenset({"people"})),
            "bob": Participant("bob", frozenset({"people"})),
            "kim": Participant("kim", frozenset({"research"}))}
        self.world = World(self.people, topics or {"c1": frozenset({"research"}),
                                                   "c2": frozenset({"people"})})
        self.config = config
        self.out: dict[tuple[str, int], list] = {}
        self.guides: dict[tuple[str, int], Guide] = {}

    def guide(self, robot, inc=1, admit=()):
        box = self.out.setdefault((robot, inc), [])
        g = Guide(robot, box.append, lambda: self.now, Ctx(self.world, robot, self.contents),
                  self.config, inc)
        for pid in admit:
            g.admit(pid)
        self.guides[(robot, inc)] = g
        return g

    def sent(self, robot, inc=1, kind=None, clear=True):
        box = self.out[(robot, inc)]
        got = [m for m in box if kind is None or isinstance(m, kind)]
        if clear:
            box.clear()
        return got

    def deliver_all(self, *guides, rounds=20):
        """Deliver every outbox to its addressee until nothing moves (no faults)."""
        by_robot = {g.robot: g for g in guides}
        for _ in range(rounds):
            moved = False
            for g in guides:
                for m in self.sent(g.robot, g.inc):
                    moved = True
                    if m.to in by_robot:
                        by_robot[m.to].handle(m)
            if not moved:
                return
        raise AssertionError("messages kept flowing")


def _pair(admit_c2=()):
    p = Pair()
    c1 = p.guide("c1", admit=("ann", "bob", "kim"))
    c2 = p.guide("c2", admit=admit_c2)
    c1.learn("c2", 1, c2.roster.holdings())
    c2.learn("c1", 1, c1.roster.holdings())
    return p, c1, c2


def _offer_ann(p, c1, c2):
    """c1 offers ann to c2 (sequence A up to the Give); the Give, undelivered."""
    c1.start("c2", GIVE)
    for m in p.sent("c1"):
        c2.handle(m)                                   # ContextRequest
    for m in p.sent("c2"):
        c1.handle(m)                                   # Context: c1 decides
    gives = p.sent("c1", kind=Give)
    assert sorted(g.pid for g in gives) == ["ann", "bob"]
    return next(g for g in gives if g.pid == "ann")


def _commit_ann(p, c1, c2):
    """c1 commits ann to c2; the Commit, undelivered."""
    give = _offer_ann(p, c1, c2)
    c2.handle(give)
    (accept,) = [m for m in p.sent("c2") if isinstance(m, Accept)]
    c1.handle(accept)
    (commit,) = p.sent("c1", kind=Commit)
    assert "ann" not in c1.roster and c1.roster.record("ann").state == GIVEN
    return commit


# -- owner_of --------------------------------------------------------------------------

def test_owner_of_is_the_guide_at_the_highest_epoch():
    a, b = Roster("c1", 1), Roster("c2", 3)
    a._hold("ann", 1)
    assert owner_of("ann", [a, b]) == ("c1", 1)
    a._give("ann", 2, "c2", 3)
    assert owner_of("ann", [a, b]) == ("c2", 3)          # committed, not yet received
    b._hold("ann", 2)
    assert owner_of("ann", [b, a]) == ("c2", 3)          # in any order
    b._leave("ann", 3)
    assert owner_of("ann", [a, b]) is None               # left the tour
    assert owner_of("nobody", [a, b]) is None


def test_owner_of_reports_records_that_disagree():
    a, b = Roster("c1", 1), Roster("c2", 1)
    a._hold("ann", 4)
    b._hold("ann", 4)
    with pytest.raises(ValueError, match=r"^ann: records at epoch 4 name \[\('c1', 1\), "
                                         r"\('c2', 1\)\]$"):
        owner_of("ann", [a, b])
    b._hold("ann", 5)
    assert owner_of("ann", [a, b]) == ("c2", 1)           # a higher epoch settles it


def test_a_roster_lists_members_holdings_and_records():
    r = Roster("c1", 2)
    r._hold("kim", 1)
    r._hold("ann", 3)
    r._give("bob", 2, "c2", 1)
    r._leave("eve", 5)
    assert r.members() == ("ann", "kim") and len(r) == 2
    assert r.holdings() == (("ann", 3), ("kim", 1))
    assert "ann" in r and "bob" not in r and "eve" not in r and "zed" not in r
    assert r.record("bob") == Record(2, "c2", 1, GIVEN)
    assert r.record("ann") == Record(3, "c1", 2, HELD)
    assert r.record("eve") == Record(5, "", 0, LEFT)
    assert r.epoch("eve") == 5 and r.epoch("zed") == 0 and r.record("zed") is None
    records = r.records()
    records.clear()
    assert len(r.records()) == 4                         # a copy


# -- a new epoch only by the holder's commit; the receiver adds only a newer one -------

def test_the_commit_makes_the_next_epoch_and_the_receiver_holds_it():
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)
    assert (commit.epoch, commit.to, commit.to_inc) == (2, "c2", 1)
    assert c1.roster.record("ann") == Record(2, "c2", 1, GIVEN)
    c2.handle(commit)
    assert c2.roster.record("ann") == Record(2, "c2", 1, HELD)
    assert [type(m) for m in p.sent("c2")] == [Ack]
    assert c1.log[-1] == "give ann c2" and c2.log[-1] == "hold ann 2"


def test_a_commit_not_above_every_known_epoch_is_acked_but_changes_nothing():
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)                       # c2 accepted ann at epoch 1
    c2.handle(Beat("c1", 1, "c2", 0, (("ann", 5),)))      # then heard of a later epoch
    c2.handle(commit)                                     # epoch 2
    assert [(a.tid, a.pid, a.epoch) for a in p.sent("c2", kind=Ack)] == [
        (commit.tid, "ann", 2)]
    assert "ann" not in c2.roster and c2.received == 0
    # a copy of a Commit already taken: acked again, held once
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)
    c2.handle(commit)
    c2.handle(commit)
    assert [a.tid for a in p.sent("c2", kind=Ack)] == [commit.tid, commit.tid]
    assert c2.roster.record("ann") == Record(2, "c2", 1, HELD)
    assert c2.received == 1 and list(c2.log).count("hold ann 2") == 1


def test_a_commit_for_an_old_incarnation_is_ignored_by_the_new_one():
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)                                # for c2#1
    c2b = p.guide("c2", 2)                                         # c2 restarted, empty
    c2b.handle(Beat("c1", 1, "c2", 0, c1.roster.holdings()))
    c2b.handle(commit)
    assert "ann" not in c2b.roster and c2b.roster.record("ann") is None
    assert p.sent("c2", 2, kind=Ack) == []                          # not even acked
    # and c1, hearing c2#2, takes back what it committed to c2#1
    c1.handle(Beat("c2", 2, "c1", 0, ()))
    assert c1.roster.record("ann") == Record(3, "c1", 1, HELD)


def test_only_beats_and_context_requests_may_be_addressed_to_any_incarnation():
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)
    c2.handle(Commit(commit.sender, commit.sender_inc, "c2", 0, commit.tid, "ann", 2))
    assert "ann" not in c2.roster and p.sent("c2") == []
    c2.handle(ContextRequest("c1", 1, "c2", 0, mode=TAKE, rid="r9"))
    (ctx,) = p.sent("c2")
    assert isinstance(ctx, Context) and ctx.rid == "r9" and ctx.to_inc == 1


def test_messages_of_a_superseded_incarnation_are_ignored():
    p, c1, c2 = _pair()
    c1.handle(Beat("c2", 2, "c1", 0, ()))                 # c2 restarted: c2#1 is dead
    p.sent("c1")
    p.now = 7.0
    c1.handle(ContextRequest("c2", 1, "c1", 0, mode=TAKE, rid="old"))   # no answer
    c1.handle(Beat("c2", 1, "c1", 0, (("ann", 9),)))      # would take ann from c1
    assert p.sent("c1") == [] and "ann" in c1.roster


def test_a_message_to_another_robot_or_from_itself_is_ignored():
    p, c1, c2 = _pair()
    c1.handle(ContextRequest("c2", 1, "c3", 0, mode=TAKE, rid="x"))
    c1.handle(ContextRequest("c1", 1, "c1", 0, mode=TAKE, rid="y"))
    assert p.sent("c1") == []


# -- before the commit nothing changes; after it, no rollback ---------------------------

def test_a_give_without_accept_is_abandoned_at_its_timeout_and_the_owner_keeps_it():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    assert c1.busy() and not c1.dismiss("ann")           # in a hand-over: stays
    for t in (1.0, 2.0, 3.0):                            # resent every retry
        p.now = t
        c1.tick()
        assert [m.tid for m in p.sent("c1", kind=Give)].count(give.tid) == 1
    p.now = CFG.timeout
    c1.tick()
    assert not c1.busy() and c1.roster.members() == ("ann", "bob", "kim")
    assert c1.roster.epoch("ann") == 1 and p.sent("c1", kind=Give) == []


def test_an_accept_after_the_timeout_commits_nothing():
    p, c1, c2 = _pair()
    c2.handle(_offer_ann(p, c1, c2))
    (accept,) = p.sent("c2", kind=Accept)
    p.now = CFG.timeout                                  # before c1's next tick
    c1.handle(accept)
    assert "ann" in c1.roster and p.sent("c1", kind=Commit) == []
    assert c1.dismiss("ann")                              # free again: in no hand-over


def test_an_accept_from_another_guide_or_twice_commits_once():
    p, c1, c2 = _pair()
    c2.handle(_offer_ann(p, c1, c2))
    (accept,) = p.sent("c2", kind=Accept)
    c1.handle(Accept("c2", 1, "c1", 1, accept.tid + "x", "ann", 1))      # unknown tid
    c1.handle(Accept("c3", 1, "c1", 1, accept.tid, "ann", 1))            # another guide
    assert "ann" in c1.roster
    c1.handle(accept)
    c1.handle(accept)
    assert len(p.sent("c1", kind=Commit)) == 1


def test_after_the_commit_the_owner_resends_until_acked_and_never_rolls_back():
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)
    for t in (1.0, 2.0, 5.0, 9.0):                       # past the give timeout too
        p.now = t
        c1.handle(Beat("c2", 1, "c1", 0, c2.roster.holdings()))   # c2 stays alive
        c1.tick()
        resent = [m for m in p.sent("c1") if isinstance(m, Commit)]
        assert [m.tid for m in resent] == [commit.tid]
        assert c1.roster.record("ann").state == GIVEN and c1.busy()
    c1.handle(Ack("c3", 1, "c1", 1, commit.tid, "ann", 2))          # another guide
    c1.handle(Ack("c2", 1, "c1", 1, commit.tid + "?", "ann", 2))    # another hand-over
    assert c1.busy()
    c1.handle(Ack("c2", 1, "c1", 1, commit.tid, "ann", 2))
    assert not c1.busy()
    p.now = 10.0
    c1.tick()
    assert p.sent("c1", kind=Commit) == []


# -- Take (sequence B) -------------------------------------------------------------------

def _take_context(p, c1, c2):
    c2.start("c1", TAKE)
    for m in p.sent("c2"):
        c1.handle(m)
    (ctx,) = p.sent("c1", kind=Context)
    return ctx


def test_a_take_is_honoured_only_for_the_epoch_it_names():
    p, c1, c2 = _pair()
    c1.handle(Take("c2", 1, "c1", 1, "t-old", "ann", 7))            # ann is at 1
    (no,) = p.sent("c1")
    assert isinstance(no, Refuse) and no.reason == "not free" and "ann" in c1.roster
    c1.handle(Take("c2", 1, "c1", 1, "t-ok", "ann", 1))
    (yes,) = p.sent("c1")
    assert isinstance(yes, Commit) and (yes.pid, yes.epoch) == ("ann", 2)
    c1.handle(Take("c2", 1, "c1", 1, "t-ok", "ann", 1))             # a copy: the same Commit
    assert p.sent("c1") == [yes]
    c1.handle(Take("c2", 1, "c1", 1, "t-again", "ann", 1))          # ann is given now
    assert [m.reason for m in p.sent("c1")] == ["not free"]


def test_a_take_of_a_participant_in_another_hand_over_is_refused():
    p, c1, c2 = _pair()
    _offer_ann(p, c1, c2)                                            # ann offered to c2
    c1.handle(Take("c2", 1, "c1", 1, "t1", "ann", 1))
    assert [m.reason for m in p.sent("c1")] == ["not free"] and "ann" in c1.roster


def test_the_owner_never_commits_its_last_member():
    p = Pair()
    c1, c2 = p.guide("c1", admit=("ann",)), p.guide("c2")
    c1.learn("c2", 1, ())
    c1.handle(Take("c2", 1, "c1", 1, "t1", "ann", 1))
    assert [m.reason for m in p.sent("c1")] == ["last member"] and "ann" in c1.roster
    # nor on an Accept: a Give made when it had two, accepted after the other left
    c1.admit("bob")
    p.sent("c1")                                         # its beat to c2, not delivered
    c1.start("c2", GIVE)
    c2.handle(p.sent("c1")[0])
    c1.handle(p.sent("c2")[0])
    (give,) = p.sent("c1", kind=Give)                    # ann (bob stays: keep one)
    assert give.pid == "ann" and c1.dismiss("bob")
    c2.handle(give)
    c1.handle(p.sent("c2", kind=Accept)[0])
    assert "ann" in c1.roster and p.sent("c1", kind=Commit) == []


def test_without_keep_one_the_last_member_can_go():
    config = GuideConfig(**{**CFG.__dict__, "keep_one": False})
    p = Pair(config=config)
    c1 = p.guide("c1", admit=("ann",))
    c1.learn("c2", 1, ())
    c1.handle(Take("c2", 1, "c1", 1, "t1", "ann", 1))
    assert [type(m) for m in p.sent("c1")] == [Commit] and c1.roster.members() == ()


def test_a_refusal_ends_a_take_and_an_offer():
    p, c1, c2 = _pair()
    ctx = _take_context(p, c1, c2)
    c2.handle(ctx)
    takes = p.sent("c2", kind=Take)
    assert sorted(t.pid for t in takes) == ["ann", "bob"] and c2.busy()
    for t in takes:
        c2.handle(Refuse("c1", 1, "c2", 1, t.tid, t.pid, "not free"))
    assert not c2.busy()
    p.now = 1.0
    c2.tick()
    assert p.sent("c2", kind=Take) == []                  # nothing left to resend
    give = _offer_ann(p, c1, c2)
    c1.handle(Refuse("c2", 1, "c1", 1, give.tid, "ann", "stale"))
    assert "ann" in c1.roster and c1.dismiss("ann")       # kept, and free again


def test_a_take_is_resent_until_its_timeout():
    p, c1, c2 = _pair()
    c2.handle(_take_context(p, c1, c2))
    tids = sorted(t.tid for t in p.sent("c2", kind=Take))
    for t in (1.0, 2.0, 3.0):
        p.now = t
        c2.tick()
        assert sorted(m.tid for m in p.sent("c2") if isinstance(m, Take)) == tids
    p.now = CFG.timeout
    c2.tick()
    assert not c2.busy() and p.sent("c2", kind=Take) == []


def test_a_context_older_than_what_the_taker_knows_leads_to_no_take():
    p, c1, c2 = _pair()
    ctx = _take_context(p, c1, c2)
    c2.handle(Beat("c1", 1, "c2", 0, (("ann", 5), ("bob", 1), ("kim", 1))))   # later news
    c2.handle(ctx)                                          # says ann is at epoch 1
    assert [t.pid for t in p.sent("c2", kind=Take)] == ["bob"]


# -- decisions only on answers to outstanding requests ---------------------------------

def test_a_context_decides_only_as_the_answer_to_an_outstanding_request():
    p, c1, c2 = _pair()
    c1.start("c2", GIVE)
    (req,) = p.sent("c1")
    c2.handle(req)
    (ctx,) = p.sent("c2")
    c1.handle(Context("c2", 1, "c1", 1, mode=GIVE, holdings=(), rid="unasked"))
    c1.handle(Context("c2", 1, "c1", 1, mode=TAKE, holdings=(), rid=req.rid))  # other mode
    c1.handle(Context("c3", 1, "c1", 1, mode=GIVE, holdings=(), rid=req.rid))  # other guide
    assert p.sent("c1", kind=Give) == []
    c1.handle(ctx)
    assert len(p.sent("c1", kind=Give)) == 2
    c1.handle(ctx)                                          # the answer again: once
    assert p.sent("c1", kind=Give) == []


def test_an_expired_request_gets_no_decision():
    p, c1, c2 = _pair()
    c1.start("c2", GIVE)
    (req,) = p.sent("c1")
    c2.handle(req)
    (ctx,) = p.sent("c2")
    p.now = CFG.timeout
    c1.tick()
    assert not c1.busy()
    c1.handle(ctx)
    assert p.sent("c1", kind=Give) == []


def test_a_context_carries_the_delta_and_the_holdings():
    p, c1, c2 = _pair()
    c2.start("c1", TAKE)
    c1.handle(p.sent("c2")[0])
    (ctx,) = p.sent("c1")
    assert ctx.holdings == (("ann", 1), ("bob", 1), ("kim", 1))
    assert ctx.delta == b"c1>c2:ann,bob,kim" and ctx.mode == TAKE
    c2.start("c1", GIVE)
    c1.handle(p.sent("c2")[0])
    (ctx,) = p.sent("c1")
    assert ctx.delta == b"c1>c2:" and ctx.mode == GIVE      # A: no profiles to the owner
    before = p.world.delta_bytes
    c2.handle(ctx)
    assert p.world.delta_bytes == before + len(ctx.delta)


# -- Give (sequence A) -----------------------------------------------------------------

def test_a_give_for_an_epoch_below_what_the_peer_knows_is_refused():
    p, c1, c2 = _pair()
    c2.handle(Beat("c1", 1, "c2", 0, (("ann", 4),)))
    c2.handle(Give("c1", 1, "c2", 1, "g1", "ann", 3, b"delta"))
    (no,) = p.sent("c2")
    assert isinstance(no, Refuse) and (no.reason, no.pid) == ("stale", "ann")


def test_a_repeated_give_gets_the_same_accept_and_its_delta_once():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    before = p.world.delta_bytes
    c2.handle(give)
    c2.handle(give)
    a, b = p.sent("c2")
    assert a == b and isinstance(a, Accept) and (a.pid, a.epoch) == ("ann", 1)
    assert p.world.delta_bytes == before + len(give.delta) and give.delta


# -- leases, restarts, re-homing -------------------------------------------------------

def test_a_silent_guide_is_dead_after_its_lease_and_its_group_rehomed():
    p, c1, c2 = _pair(admit_c2=("zoe",))
    p.now = CFG.lease
    c1.tick()
    assert "zoe" not in c1.roster                           # not more than a lease yet
    p.now = CFG.lease + 0.01
    c1.tick()
    assert c1.roster.record("zoe") == Record(2, "c1", 1, HELD)
    p.now = 30.0
    c1.tick()                                               # re-homed once
    assert c1.roster.epoch("zoe") == 2 and c1.log.count("hold zoe 2") == 1


def test_forgetting_a_visitor_this_guide_holds_no_record_of():
    # an erasure reaches every guide: c2 never held ann (it only knows c1 has her), nor
    # anyone called nobody; it forgets nothing it needs, and re-homes ann were c1 to die
    p, c1, c2 = _pair()
    assert c2.forget("ann") and c2.forget("nobody")
    assert c2.roster.record("ann") is None and c2.roster.members() == ()
    p.now = CFG.lease + 0.01
    c2.tick()
    assert c2.roster.members() == ("ann", "bob", "kim")


def test_rehoming_takes_back_what_was_committed_or_offered_to_the_dead():
    p, c1, c2 = _pair()
    _commit_ann(p, c1, c2)                                  # committed, the Commit lost
    p2 = Pair()
    d1, d2 = p2.guide("c1", admit=("ann", "bob")), p2.guide("c2", admit=("kim",))
    d1.learn("c2", 1, d2.roster.holdings())
    d2.learn("c1", 1, d1.roster.holdings())
    d1.admit("eve")                                         # after its last beat
    d2.handle(Give("c1", 1, "c2", 1, "g1", "eve", 1, b""))  # c2 is offered eve by c1
    for net, survivor in ((p, c1), (p2, d2)):
        net.now = CFG.lease + 1
        survivor.tick()
    assert c1.roster.record("ann") == Record(3, "c1", 1, HELD)     # above the commit's 2
    assert c1.roster.epoch("bob") == 1                              # its own, untouched
    assert d2.roster.members() == ("ann", "bob", "eve", "kim")      # c1 died offering eve
    assert d2.roster.epoch("eve") == 2


def test_a_restart_supersedes_the_old_incarnation_at_once():
    p, c1, c2 = _pair(admit_c2=("zoe",))
    c1.handle(Beat("c2", 2, "c1", 0, ()))                  # c2 is back, empty
    assert c1.roster.record("zoe") == Record(2, "c1", 1, HELD)
    c1.tick()
    (beat,) = p.sent("c1", kind=Beat)
    assert beat.to == "c2" and dict(beat.holdings)["zoe"] == 2


def test_a_guide_that_learns_it_is_superseded_drops_the_participant():
    p, c1, c2 = _pair()
    c1.handle(Beat("c2", 1, "c1", 0, (("ann", 3),)))
    assert "ann" not in c1.roster and c1.roster.record("ann") == Record(3, "c2", 1, GIVEN)
    # the same epoch (only a partition makes that): the higher holder id keeps it
    c1.handle(Beat("c2", 1, "c1", 0, (("bob", 1),)))
    assert "bob" not in c1.roster and c1.roster.record("bob") == Record(1, "c2", 1, GIVEN)
    assert "kim" in c1.roster


def test_a_guide_heard_again_after_its_lease_is_alive_and_higher_epochs_win():
    p, c1, c2 = _pair(admit_c2=("zoe",))
    p.now = CFG.lease + 1
    c1.tick()
    c2.tick()                                               # each takes the other's group
    assert "zoe" in c1.roster and "ann" in c2.roster
    beats = (Beat("c2", 1, "c1", 0, c2.roster.holdings()),
             Beat("c1", 1, "c2", 0, c1.roster.holdings()))     # sent at once
    c1.handle(beats[0])
    c2.handle(beats[1])
    # each kept what it holds at the higher epoch: the other's group, once each
    assert c1.roster.members() == ("zoe",) and c2.roster.members() == ("ann", "bob", "kim")


# -- the public calls ------------------------------------------------------------------

@pytest.mark.parametrize("timing", [dict(retry=0.0), dict(beat=0.0), dict(beat=8.0),
                                    dict(timeout=0.0), dict(beat=9.0, lease=8.0)])
def test_bad_timing_is_refused(timing):
    with pytest.raises(BadArguments, match="bad timing"):
        GuideConfig(**{**CFG.__dict__, **timing})


def test_admit_start_and_dismiss_check_their_arguments():
    p, c1, c2 = _pair()
    with pytest.raises(BadArguments, match="ann is already known; it moves only by hand-over"):
        c1.admit("ann")
    with pytest.raises(BadArguments, match="zoe is already known"):
        c2.handle(Beat("c1", 1, "c2", 0, (("zoe", 1),)))
        c2.admit("zoe")                                     # known from c1's beat
    with pytest.raises(BadArguments, match="mode 'swap' is neither 'give' nor 'take'"):
        c1.start("c2", "swap")
    assert c1.dismiss("kim") and c1.roster.record("kim") == Record(2, "", 0, LEFT)
    assert c1.log[-1] == "left kim 2" and not c1.dismiss("kim") and not c2.dismiss("ann")
    assert owner_of("kim", [c1.roster, c2.roster]) is None


def test_a_visitor_who_left_may_be_admitted_again_above_their_departure():
    # a returning visitor (their return code gives them their id again) joins another guide
    p, c1, c2 = _pair()
    with pytest.raises(BadArguments, match="kim is already known"):
        c2.admit("kim")                                   # held by c1: only by hand-over
    assert c1.dismiss("kim")
    p.now = CFG.beat
    c1.tick()                                             # the departure, in c1's beat
    p.deliver_all(c1, c2)
    assert c2.ledger.get("kim") == (2, "", 0)             # c2 knows kim left
    c2.admit("kim")
    assert c2.roster.record("kim") == Record(3, "c2", 1, HELD) and c2.received == 0
    p.now += CFG.beat
    c2.tick()
    p.deliver_all(c1, c2)
    assert owner_of("kim", [c1.roster, c2.roster]) == ("c2", 1)
    assert c1.ledger.get("kim") == (3, "c2", 1) and c1.roster.record("kim").state == LEFT
    assert c1.dismiss("ann")
    c1.admit("ann")                                       # back with the same guide
    assert c1.roster.record("ann") == Record(3, "c1", 1, HELD)


def test_meet_greets_a_guide_with_this_group():
    p, c1, c2 = _pair()
    c1.meet("c3")
    (beat,) = p.sent("c1")
    assert (beat.sender, beat.sender_inc, beat.to, beat.to_inc, beat.holdings) == (
        "c1", 1, "c3", 0, (("ann", 1), ("bob", 1), ("kim", 1)))


def test_beats_go_to_every_known_peer_every_beat():
    p, c1, c2 = _pair()
    c1.learn("c3", 4, ())
    c1.tick()
    assert sorted((b.to, b.to_inc) for b in p.sent("c1", kind=Beat)) == [("c2", 0), ("c3", 0)]
    p.now = 0.5
    c1.tick()
    assert p.sent("c1", kind=Beat) == []
    p.now = 1.0
    c1.tick()
    assert len(p.sent("c1", kind=Beat)) == 2


# -- what the mutation run left alive --------------------------------------------------

def test_refusals_answer_the_take_they_refuse():
    p, c1, c2 = _pair()
    c1.handle(Take("c2", 1, "c1", 1, "t1", "ann", 7))
    c1.handle(Take("c2", 1, "c1", 1, "t2", "nobody", 1))          # never held
    assert p.sent("c1") == [Refuse("c1", 1, "c2", 1, "t1", "ann", "not free"),
                            Refuse("c1", 1, "c2", 1, "t2", "nobody", "not free")]
    q = Pair()
    d1 = q.guide("c1", admit=("ann",))
    d1.learn("c2", 1, ())
    d1.handle(Take("c2", 1, "c1", 1, "t3", "ann", 1))
    assert q.sent("c1") == [Refuse("c1", 1, "c2", 1, "t3", "ann", "last member")]


def test_a_dismissed_participant_stays_out_when_the_peer_dies():
    p, c1, c2 = _pair(admit_c2=("zoe",))
    assert c1.dismiss("kim")
    p.now = CFG.lease + 1
    c1.tick()                                             # c2 is dead: zoe re-homed
    assert c1.roster.members() == ("ann", "bob", "zoe")
    assert c1.roster.record("kim") == Record(2, "", 0, LEFT)


def test_the_takes_of_a_dead_peer_are_not_resent():
    p = Pair(config=GuideConfig(**{**CFG.__dict__, "timeout": 20.0}))   # outlives a lease
    c1, c2 = p.guide("c1", admit=("ann", "bob", "kim")), p.guide("c2")
    c1.learn("c2", 1, ())
    c2.learn("c1", 1, c1.roster.holdings())
    c2.handle(_take_context(p, c1, c2))
    assert p.sent("c2", kind=Take)
    p.now = CFG.lease + 1                                 # c1 silent: dead
    c2.tick()
    p.sent("c2")
    p.now += CFG.retry
    c2.tick()
    assert p.sent("c2", kind=Take) == []


def test_ids_count_up_per_incarnation():
    p, c1, c2 = _pair()
    c1.start("c2", GIVE)
    (req,) = p.sent("c1")
    assert req.rid == "c1#1:1"
    c2.handle(req)
    c1.handle(p.sent("c2")[0])
    assert [g.tid for g in p.sent("c1", kind=Give)] == ["c1#1:2", "c1#1:3"]
    assert p.guide("c1", 2).roster.incarnation == 2
    p.guides[("c1", 2)].start("c2", TAKE)
    assert p.sent("c1", 2)[0].rid == "c1#2:1"


def test_gives_and_commits_wait_a_retry_before_they_are_resent():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    p.now = CFG.retry / 2
    c1.tick()
    assert p.sent("c1", kind=Give) == []
    c2.handle(give)
    c1.handle(p.sent("c2", kind=Accept)[0])            # committed at 0.5
    assert len(p.sent("c1", kind=Commit)) == 1
    p.now = CFG.retry
    c1.tick()                                         # the other Give is due, not the Commit
    assert p.sent("c1", kind=Commit) == []
    p.now = CFG.retry * 1.5
    c1.tick()
    assert len(p.sent("c1", kind=Commit)) == 1


def test_deltas_go_to_and_come_from_the_right_guide():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    assert give.delta == b"c1>c2:ann"                  # what c2 lacks about ann
    c2.handle(give)
    assert p.world.imports == [("c1", "c2"), ("c2", "c1")]   # c1 read c2's Context; c2 the Give


def test_a_stale_give_is_refused_to_its_sender():
    p, c1, c2 = _pair()
    c2.handle(Beat("c1", 1, "c2", 0, (("ann", 4),)))
    c2.handle(Give("c1", 1, "c2", 1, "g1", "ann", 3, b""))
    assert p.sent("c2") == [Refuse("c2", 1, "c1", 1, "g1", "ann", "stale")]


def test_an_accept_after_the_owner_was_superseded_commits_nothing():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    c2.handle(give)
    (accept,) = p.sent("c2", kind=Accept)
    c1.handle(Beat("c2", 1, "c1", 0, (("ann", 5),)))   # ann is c2's at 5 (a re-homing)
    c1.handle(accept)
    assert p.sent("c1", kind=Commit) == []
    assert c1.roster.record("ann") == Record(5, "c2", 1, GIVEN)


def test_requests_go_to_any_incarnation_and_defaults_hold():
    p, c1, c2 = _pair()
    c1.start("c2", GIVE)
    (req,) = p.sent("c1")
    assert (req.to, req.to_inc, req.sender_inc) == ("c2", 0, 1)     # c2#1 is known
    g = Guide("c9", lambda m: None, lambda: 0.0, Ctx(p.world, "c9"))
    assert g.inc == 1 and g.config == GuideConfig()
    assert GuideConfig(timeout=0.5).timeout == 0.5
    c1.handle(Message("c2", 1, "c1", 1))               # a kind it has no handler for
    assert p.sent("c1") == []


def test_takes_and_resends_wait_a_retry_each_time():
    p, c1, c2 = _pair()
    c2.handle(_take_context(p, c1, c2))
    p.sent("c2")
    p.now = CFG.retry / 2
    c2.tick()
    assert p.sent("c2", kind=Take) == []
    for t in (1.0, 1.5, 2.0, 2.5):                    # resent at 1 and 2 only
        p.now = t
        c2.tick()
        assert len(p.sent("c2", kind=Take)) == (2 if t in (1.0, 2.0) else 0), t
    q, d1, d2 = _pair()
    _offer_ann(q, d1, d2)
    for t in (1.0, 1.5, 2.0):
        q.now = t
        d1.tick()
        assert len(q.sent("c1", kind=Give)) == (2 if t != 1.5 else 0), t


def test_a_commit_is_taken_only_as_the_take_or_accept_named_it():
    p, c1, c2 = _pair()
    c2.handle(Commit("c1", 1, "c2", 1, "t9", "newbie", 1))        # nobody asked
    assert c2.roster.record("newbie") is None and c2.unsolicited == 1
    commit = _commit_ann(p, c1, c2)                 # c2 accepted (c1, ann, epoch 1)
    for wrong in (Commit("c3", 1, "c2", 1, commit.tid, "ann", 2),      # another guide
                  Commit("c1", 1, "c2", 1, commit.tid, "bob", 2),      # another visitor
                  Commit("c1", 1, "c2", 1, commit.tid, "ann", 3),      # another epoch
                  Commit("c1", 1, "c2", 1, "c1#1:99", "ann", 2)):      # another hand-over
        c2.handle(wrong)
    assert "ann" not in c2.roster and "bob" not in c2.roster
    assert c2.unsolicited == 5 and p.sent("c2") == []                  # none acked
    c2.handle(commit)
    assert c2.roster.record("ann") == Record(2, "c2", 1, HELD) and c2.unsolicited == 5


def test_after_a_partition_healed_a_real_death_is_still_noticed():
    p, c1, c2 = _pair(admit_c2=("zoe",))
    p.now = CFG.lease + 1
    c1.tick()                                             # a cut: c2 taken for dead
    assert "zoe" in c1.roster
    c1.handle(Beat("c2", 1, "c1", 0, (("zoe", 3),)))      # healed: c2 is back, zoe its
    assert "zoe" not in c1.roster
    p.now += CFG.lease + 1                                # and now it dies for real
    c1.tick()
    assert c1.roster.record("zoe") == Record(4, "c1", 1, HELD)


def test_keep_one_and_the_detail_threshold_are_the_configured_ones():
    people = {"ann": Participant("ann", frozenset({"people"})),
              "bob": Participant("bob", frozenset({"people"}))}
    for mode in (GIVE, TAKE):
        config = GuideConfig(**{**CFG.__dict__, "keep_one": False})
        p = Pair(people, {"c1": frozenset({"research"}), "c2": frozenset({"people"})}, config)
        c1, c2 = p.guide("c1", admit=("ann", "bob")), p.guide("c2")
        c1.learn("c2", 1, ())
        c2.learn("c1", 1, c1.roster.holdings())
        (c1 if mode == GIVE else c2).start("c2" if mode == GIVE else "c1", mode)
        p.deliver_all(c1, c2)
        assert c1.roster.members() == () and c2.roster.members() == ("ann", "bob"), mode
    # others' knowledge: at c2 (with dan) ann would hear r2, r3, details, since half of a
    # group of two wants them; with the threshold at 1.0 it would not, and she stays
    contents = {c.id: c for c in (Content("r1", "research", "introduction", "o1"),
                                  Content("r2", "research", "details", "o1"),
                                  Content("r3", "research", "details", "o1"),
                                  Content("h1", "history", "introduction", "o2"))}
    people = {"ann": Participant("ann", frozenset({"research", "history"})),
              "cy": Participant("cy", frozenset({"history"})),
              "dan": Participant("dan", frozenset({"art"}))}
    for threshold, joined in ((0.5, ("ann", "dan")), (1.0, ("dan",))):
        for mode in (GIVE, TAKE):
            config = GuideConfig(**{**CFG.__dict__, "strategy": "others_knowledge",
                                    "detail_threshold": threshold})
            p = Pair(people, {"c1": frozenset({"history"}), "c2": frozenset({"research"})},
                     config, contents)
            c1, c2 = p.guide("c1", admit=("ann", "cy")), p.guide("c2", admit=("dan",))
            c1.learn("c2", 1, c2.roster.holdings())
            c2.learn("c1", 1, c1.roster.holdings())
            (c1 if mode == GIVE else c2).start("c2" if mode == GIVE else "c1", mode)
            p.deliver_all(c1, c2)
            assert c2.roster.members() == joined, (threshold, mode)


def test_the_transfer_cost_and_keep_one_hold_in_both_sequences():
    # ann gains one topic by moving (research at c1; people and history at c2): not more
    # than a cost of 1. bob has nothing left at c1: he moves whatever the cost. c1 keeps one.
    people = {"ann": Participant("ann", frozenset({"research", "people", "history"})),
              "bob": Participant("bob", frozenset({"people"}))}
    topics = {"c1": frozenset({"research"}), "c2": frozenset({"people", "history"})}
    for cost, moved in ((1.0, ("bob",)), (0.5, ("ann",))):
        for mode in (GIVE, TAKE):
            p = Pair(people, topics, GuideConfig(**{**CFG.__dict__, "transfer_cost": cost}))
            c1, c2 = p.guide("c1", admit=("ann", "bob")), p.guide("c2")
            c1.learn("c2", 1, ())
            c2.learn("c1", 1, c1.roster.holdings())
            asker, other = (c1, c2) if mode == GIVE else (c2, c1)
            asker.start(other.robot, mode)
            for m in p.sent(asker.robot):
                other.handle(m)                                  # ContextRequest
            for m in p.sent(other.robot):
                asker.handle(m)                                  # Context: the decision
            asked = p.sent(asker.robot, kind=Give if mode == GIVE else Take, clear=False)
            assert tuple(m.pid for m in asked) == moved, (cost, mode)   # nothing refused
            p.deliver_all(c1, c2)
            assert c2.roster.members() == moved, (cost, mode)


def test_a_copy_of_a_give_after_its_commit_is_refused_as_stale():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    c2.handle(give)
    c1.handle(p.sent("c2", kind=Accept)[0])
    c2.handle(p.sent("c1", kind=Commit)[0])
    p.sent("c2")
    c2.handle(give)                                   # late, after ann is c2's
    assert p.sent("c2") == [Refuse("c2", 1, "c1", 1, give.tid, "ann", "stale")]


def test_forget_waits_for_the_hand_overs_of_that_participant_only():
    p, c1, c2 = _pair()
    commit = _commit_ann(p, c1, c2)                   # ann committed, not yet acked
    assert not c1.forget("ann") and c1.roster.record("ann").state == GIVEN
    assert c1.dismiss("kim") and c1.forget("kim")     # in no hand-over: forgotten
    c2.handle(commit)
    c1.handle(p.sent("c2", kind=Ack)[0])
    assert c1.forget("ann") and c1.roster.record("ann") is None
    # the taker: not while its Take of bob is out; another visitor meanwhile
    q, d1, d2 = _pair()
    d2.handle(_take_context(q, d1, d2))
    assert [t.pid for t in q.sent("c2", kind=Take)] == ["ann", "bob"]
    assert not d2.forget("bob") and d2.forget("zed")


def test_forgetting_one_visitor_keeps_what_was_promised_for_another():
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    c2.handle(give)
    (accept,) = p.sent("c2", kind=Accept)
    assert c2.forget("kim")                          # c2 never held kim
    c2.handle(give)                                  # a copy: the same Accept, delta once
    assert p.sent("c2") == [accept] and p.world.imports.count(("c2", "c1")) == 1
    c1.handle(accept)
    c2.handle(p.sent("c1", kind=Commit)[0])
    assert "ann" in c2.roster and c2.unsolicited == 0


def test_a_forgotten_visitor_may_come_back():
    p, c1, c2 = _pair()
    assert c1.dismiss("kim") and c1.forget("kim")
    c1.admit("kim")                                  # another day, a new tour
    assert c1.roster.record("kim") == Record(1, "c1", 1, HELD)


def test_a_death_leaves_the_takes_to_other_guides_alone():
    p = Pair(topics={"c1": frozenset({"research"}), "c2": frozenset({"history"}),
                     "c3": frozenset({"people"})},
             config=GuideConfig(**{**CFG.__dict__, "timeout": 20.0}))   # outlives a lease
    c1, c2, c3 = p.guide("c1", admit=("ann", "bob", "kim")), p.guide("c2"), p.guide("c3")
    for g in (c1, c2):
        c3.learn(g.robot, 1, g.roster.holdings())
    c3.start("c1", TAKE)
    for m in p.sent("c3"):
        c1.handle(m)
    c3.handle(p.sent("c1", kind=Context)[0])
    takes = p.sent("c3", kind=Take)
    assert takes and {t.to for t in takes} == {"c1"}
    p.now = CFG.lease / 2
    c3.handle(Beat("c1", 1, "c3", 0, c1.roster.holdings()))   # c1 stays alive; c2 does not
    p.now = CFG.lease + 1
    c3.tick()                                        # c2#1 dead; c1#1 (the same inc) is not
    p.sent("c3")
    p.now += CFG.retry
    c3.tick()
    assert sorted(t.pid for t in p.sent("c3", kind=Take)) == sorted(t.pid for t in takes)


def test_a_dismissed_participant_is_not_rehomed_when_its_guide_dies_later():
    p, c1, c2 = _pair()
    assert c1.dismiss("kim")
    c1.tick()
    (beat,) = p.sent("c1", kind=Beat)                             # the departure travels
    assert ("kim", 2, "", 0) in beat.entries and "kim" not in dict(beat.holdings)
    c2.handle(beat)
    p.now = CFG.lease + 1
    c2.tick()                                                     # c1 died after its beat
    assert "kim" not in c2.roster
    assert owner_of("kim", [c1.roster, c2.roster]) is None


def test_a_visitor_forgotten_while_their_hand_over_to_this_guide_is_under_way_arrives():
    # c2 accepted ann from c1 when ann's old data here ran out (retention, an erasure):
    # the Commit c1 sends next is still c2's to take, or ann would be in no group at all
    p, c1, c2 = _pair()
    give = _offer_ann(p, c1, c2)
    c2.handle(give)
    (accept,) = [m for m in p.sent("c2") if isinstance(m, Accept)]
    assert c2.forget("ann")
    c1.handle(accept)
    (commit,) = p.sent("c1", kind=Commit)
    c2.handle(commit)
    assert "ann" in c2.roster and c2.unsolicited == 0
    assert [type(m) for m in p.sent("c2")] == [Ack]
