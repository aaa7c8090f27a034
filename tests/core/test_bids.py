"""The bids rule (mrtm.core.bids): which quote wins, and which is no quote."""
import pytest

from mrtm.core.bids import BidRule, Quote, best, check_quote, parse_rule
from mrtm.core.errors import ConfigError

START, END = 1000.0, 4600.0
RICH_FAR = Quote("cobot2", 800, START + 240)      # knows the group's topics, 4 min away
POOR_NEAR = Quote("cobot1", 300, START + 20)
NEAR_TOO = Quote("cobot3", 780, START + 30)


def test_coverage_first_takes_the_guide_with_the_most_to_tell():
    assert best([POOR_NEAR, RICH_FAR], BidRule(), START) == RICH_FAR


def test_coverage_within_the_tie_goes_to_the_earliest_arrival():
    assert best([POOR_NEAR, RICH_FAR, NEAR_TOO], BidRule(), START) == RICH_FAR
    assert best([POOR_NEAR, RICH_FAR, NEAR_TOO], BidRule(tie_permille=50), START) == NEAR_TOO


def test_wait_first_takes_the_nearest_and_coverage_breaks_its_ties():
    assert best([POOR_NEAR, RICH_FAR], BidRule("wait"), START) == POOR_NEAR
    assert best([POOR_NEAR, RICH_FAR, NEAR_TOO], BidRule("wait", tie_s=15), START) == NEAR_TOO


def test_a_score_weighs_a_minute_of_wait_against_coverage():
    # 800 - 4 min x 10 = 760 against 780 - 0.5 x 10 = 775
    assert best([RICH_FAR, NEAR_TOO], BidRule("score", per_minute=10), START) == NEAR_TOO
    assert best([RICH_FAR, NEAR_TOO], BidRule("score", per_minute=1), START) == RICH_FAR


def test_full_ties_go_to_the_robot_id_and_no_quote_is_none():
    a, b = Quote("cobot2", 500, START), Quote("cobot1", 500, START)
    for rule in ("coverage", "wait", "score"):
        assert best([a, b], BidRule(rule), START) == b
    assert best([], BidRule(), START) is None


@pytest.mark.parametrize("reply", [
    {"guide": "cobot9", "coverage": 500, "arrival": START},          # speaks for another
    {"guide": "cobot1", "coverage": 1001, "arrival": START},
    {"guide": "cobot1", "coverage": -1, "arrival": START},
    {"guide": "cobot1", "coverage": 500, "arrival": START - 61},     # before the window
    {"guide": "cobot1", "coverage": 500, "arrival": END + 1},        # after it
    {"guide": "cobot1", "coverage": "lots", "arrival": START},
    {"guide": "cobot1"},
])
def test_a_quote_out_of_range_is_no_quote(reply):
    assert check_quote("cobot1", reply, START, END) is None


def test_a_quote_in_range_is_read():
    assert check_quote("cobot1", {"guide": "cobot1", "coverage": 1000, "arrival": END},
                       START, END) == Quote("cobot1", 1000, END)


def test_the_config_names_what_is_wrong():
    assert parse_rule(None, "k") == BidRule()
    assert parse_rule({"rule": "wait", "tie_s": 30}, "k") == BidRule("wait", tie_s=30.0)
    with pytest.raises(ConfigError, match=r"k.rule: bids rule 'cheapest': one of coverage"):
        parse_rule({"rule": "cheapest"}, "k")
    with pytest.raises(ConfigError, match=r"k.tie_s: a number at least 0, not -1"):
        parse_rule({"tie_s": -1}, "k")
    with pytest.raises(ConfigError, match=r"k.speed: unknown key"):
        parse_rule({"speed": 1}, "k")
