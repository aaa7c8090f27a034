"""Hand-driven runs of the exchange: both sequences, a stale Commit, a lost Ack, a crash."""
from collab_sim import Net, World
from mrtm.collab import GIVE, TAKE, Ack, Commit, GuideConfig, owner_of
from mrtm.semantic.concepts import Participant

# the bare protocol: a participant handed over may be handed straight back
CFG = GuideConfig(strategy="interests", timeout=4.0, retry=1.0, beat=1.0, lease=8.0,
                  settle_in=False)


def two(cost=0.0):
    people = {p: Participant(p, frozenset({"people"})) for p in ("ann", "bob")}
    people["kim"] = Participant("kim", frozenset({"research"}))
    world = World(people, {"c1": frozenset({"research"}), "c2": frozenset({"people"})})
    net = Net(world, GuideConfig(**{**CFG.__dict__, "transfer_cost": cost}))
    c1, c2 = net.add("c1"), net.add("c2")
    for p in ("ann", "bob", "kim"):
        c1.admit(p)
    c2.learn("c1", 1, c1.roster.holdings())
    c1.learn("c2", 1, c2.roster.holdings())
    return net, c1, c2


def run(net, keep=lambda m: True):
    while net.inflight:
        msg, _ = net.inflight[0]
        net.deliver(0) if keep(msg) else net.inflight.pop(0)
        net.check(1.0)


def test_giving_a_and_taking_over_b_move_the_better_matches():
    for mode, starter in ((GIVE, "c1"), (TAKE, "c2")):
        net, c1, c2 = two()
        net.guides[starter].start("c2" if starter == "c1" else "c1", mode)
        run(net)
        assert c2.roster.members() == ("ann", "bob") and c1.roster.members() == ("kim",)
        assert c1.roster.epoch("ann") == c2.roster.epoch("ann") == 2
        assert net.world.delta_bytes > 0 and not c1.busy() and not c2.busy()


def test_stale_duplicate_commit_is_ignored():
    net, c1, c2 = two(cost=-2.0)          # losses of 1 move: ann can come back
    c1.start("c2", GIVE)
    old = []
    run(net, keep=lambda m: old.append(m) or True)
    stale = [m for m in old if isinstance(m, Commit) and m.pid == "ann"][0]
    c2.start("c1", GIVE)                  # c2 gives ann (and no more: keeps one) back
    run(net)
    assert "ann" in c1.roster and c1.roster.epoch("ann") == 3
    net.inflight.append((stale, net.now))  # the network delivers the old epoch-2 Commit again
    run(net)
    assert "ann" not in c2.roster and owner_of("ann", net.rosters()) == ("c1", 1)


def test_lost_ack_is_resent_without_a_duplicate():
    net, c1, c2 = two()
    c1.start("c2", GIVE)
    run(net, keep=lambda m: not isinstance(m, Ack))
    assert c2.roster.members() == ("ann", "bob") and c1.busy()
    for _ in range(3):
        net.advance(1.0)
        run(net)
        net.check(1.0)
    assert not c1.busy() and c2.roster.members() == ("ann", "bob")


def test_receiver_dies_after_commit_owner_rehomes_after_lease():
    net, c1, c2 = two()
    c1.start("c2", GIVE)
    run(net, keep=lambda m: not isinstance(m, Commit))   # commits lost, then c2 dies
    assert owner_of("ann", net.rosters()) == ("c2", 1) and "ann" not in c1.roster
    net.crash("c2")
    for _ in range(10):
        net.advance(1.0)
        run(net, keep=lambda m: False)
        net.check(1.0)
    assert c1.roster.members() == ("ann", "bob", "kim") and c1.roster.epoch("ann") == 3


def test_restart_comes_back_empty_and_its_group_is_rehomed_at_once():
    net, c1, c2 = two()
    c1.start("c2", GIVE)
    run(net)
    net.crash("c2")
    c2b = net.restart("c2")
    run(net)
    assert c2b.roster.members() == () and c1.roster.members() == ("ann", "bob", "kim")


def test_a_dismissed_participant_leaves_every_group_and_cannot_be_taken():
    net, c1, c2 = two()
    assert c1.dismiss("kim")
    assert "kim" not in c1.roster.members()
    assert owner_of("kim", [c1.roster, c2.roster]) is None
    assert not c1.dismiss("kim")            # not held any more
    c2.start("c1", TAKE)
    run(net)
    assert "kim" not in c2.roster.members() and "kim" not in c1.roster.members()


def test_a_partition_longer_than_the_lease_heals_to_one_group_each():
    net, c1, c2 = two()
    c1.start("c2", GIVE)
    run(net)
    assert c2.roster.members() == ("ann", "bob") and c1.roster.members() == ("kim",)
    for _ in range(12):                  # cut: nothing gets through, beats neither
        net.inflight.clear()
        net.now += 1.0
        c1.tick()
        c2.tick()
    # each believes the other dead and has re-homed its group (the partition's duplicates)
    assert c1.roster.members() == ("ann", "bob", "kim") == c2.roster.members()
    for _ in range(4):                   # healed (the invariant is checked once it settled)
        net.advance(1.0)
        while net.inflight:
            net.deliver(0)
    held = {p: [g.robot for g in (c1, c2) if p in g.roster] for p in ("ann", "bob", "kim")}
    assert all(len(robots) == 1 for robots in held.values()), held
    owner_of("ann", [c1.roster, c2.roster])     # the records agree


def test_a_commit_no_take_or_accept_asked_for_is_never_taken():
    # a third guide (a member of the team, signing as itself) commits c1's participant to
    # c2 at an epoch above any known: c2 asked nothing of it, so ann stays c1's alone
    net, c1, c2 = two()
    forged = Commit("c3", 1, "c2", 1, "c3#1:7", "ann", 9)
    net.inflight.append((forged, net.now))
    run(net)
    assert "ann" not in c2.roster and c2.unsolicited == 1
    assert owner_of("ann", net.rosters()) == ("c1", 1)
    # nor one from the owner itself that c2 never asked for
    net.inflight.append((Commit("c1", 1, "c2", 1, "c1#1:99", "ann", 2), net.now))
    run(net)
    assert "ann" not in c2.roster and owner_of("ann", net.rosters()) == ("c1", 1)
    # the exchange c2 does ask for still moves ann
    c1.start("c2", GIVE)
    run(net)
    assert "ann" in c2.roster and owner_of("ann", net.rosters()) == ("c2", 1)


def test_a_guide_forgets_only_whom_it_no_longer_holds_and_keeps_a_live_peers_claim():
    net, c1, c2 = two()
    assert not c1.forget("ann")                     # held: nothing forgotten
    c1.start("c2", GIVE)
    run(net)
    assert c2.roster.members() == ("ann", "bob")
    assert c1.forget("ann") and c1.roster.record("ann") is None
    assert c1.dismiss("kim") and c1.forget("kim") and c1.roster.record("kim") is None
    net.crash("c2")                                 # c1 still re-homes what c2 held
    for _ in range(10):
        net.advance(1.0)
        run(net, keep=lambda m: False)
    assert c1.roster.members() == ("ann", "bob") and c1.received == 2
    assert c1.log.maxlen is not None and list(c1.log)[-2:] == ["hold ann 3", "hold bob 3"]
