"""A day at the desk (mrtm.evaluation.day): who is booked for whom, and what it gives."""
import pytest

from mrtm.evaluation import day
from mrtm.evaluation.day import BOOKING_WAYS, DayConfig, run_days, simulate_day

SMALL = DayConfig(guides=4, groups=8, floors=3, offices_per_floor=8, day_s=4 * 3600.0)


def test_booking_in_the_language_tours_everyone_in_it_and_the_blind_one_does_not():
    blind = [simulate_day(SMALL, s, "first_free_any") for s in range(4)]
    for booking in ("first_free", "bids", "bids_planned"):
        d = [simulate_day(SMALL, s, booking) for s in range(4)]
        assert all(x["in_language"] == x["visitors"] for x in d), booking
    assert sum(x["in_language"] for x in blind) < sum(x["visitors"] for x in blind)


def test_a_day_is_the_same_for_every_booking_and_every_run():
    a, b = simulate_day(SMALL, 3, "bids"), simulate_day(SMALL, 3, "bids")
    assert a == b
    sizes = {sum(1 for _ in simulate_day(SMALL, 3, bk)["waits"]) for bk in BOOKING_WAYS}
    assert sizes == {SMALL.groups}
    assert all(w >= 0 for w in a["waits"])


def test_bids_take_the_guide_that_knows_the_groups_topics_though_another_is_nearer():
    test, _, groups = day._day(SMALL, 1)
    group = groups[0]
    near = day._Guide("cobot1", frozenset(), ("en", "es", "fr"), "Elevator-1")
    far = day._Guide("cobot2", group.interests, ("en", "es", "fr"), "Office-3008")
    assert day._choose("bids", test, [near, far], group, group.arrival, day.TOUR) is far
    assert day._choose("bids_planned", test, [near, far], group, group.arrival,
                       day.TOUR) is far
    assert day._choose("first_free", test, [far, near], group, group.arrival,
                       day.TOUR) is near
    assert day._offer(test, near, group.interests) == 0
    assert day._offer(test, far, group.interests) == 1000


def test_the_report_compares_bids_with_first_free():
    data = run_days(SMALL, 3)
    assert set(data["bookings"]) == set(BOOKING_WAYS)
    d = data["bids_over_first_free"]
    b, f = data["bookings"]["bids"], data["bookings"]["first_free"]
    assert d["coverage_points"] == pytest.approx(100 * (b["coverage"] - f["coverage"]))
    assert d["met"] == (d["coverage_points"] >= 5 and d["mean_wait_s"] <= 30)
    assert 0 <= b["with_a_choice"] <= 1 and f["worst_wait_s"] >= f["mean_wait_s"]
    with pytest.raises(ValueError, match="booking 'cheapest'"):
        simulate_day(SMALL, 0, "cheapest")


def test_an_exchange_that_knows_languages_keeps_everyone_in_theirs():
    from mrtm.evaluation.day import exchange_languages
    from mrtm.evaluation.generator import SetConfig
    x = exchange_languages(3, 0, SetConfig(floors=3, offices_per_floor=8))
    aware, blind = x["ways"]["language_aware"], x["ways"]["language_blind"]
    assert aware["in_language_at_end"] == 1.0
    assert blind["in_language_at_end"] <= 1.0
    assert 0 < aware["coverage"] <= 1 and 0 < blind["coverage"] <= 1


def test_a_member_toured_in_another_language_hears_nothing_but_is_planned_for_as_told():
    from mrtm.evaluation.generator import SetConfig, generate_set
    from mrtm.evaluation.simulation import SimConfig, simulate
    from mrtm.semantic.concepts import Participant
    test = generate_set(SetConfig(floors=3, offices_per_floor=8), 2)
    group = test.robots[0].participants
    lone = group[0]
    for pid in group:                        # one French visitor in a Spanish group
        p = test.participants[pid]
        test.participants[pid] = Participant(p.id, p.interests, p.knowledge, {
            **p.profile, "language": "fr" if pid == lone else "es"})
    for pid in test.robots[1].participants:
        p = test.participants[pid]
        test.participants[pid] = Participant(p.id, p.interests, p.knowledge,
                                             {**p.profile, "language": "en"})
    cfg = SimConfig(strategy="ordered", knowledge="ledger", languages=(("es",), ("en",)))
    result = simulate(test, cfg)          # ends: what was told counts as told in the plan
    assert result.heard[lone] == set()
    assert all(result.heard[p] for p in group if p != lone)
