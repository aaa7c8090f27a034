"""Return codes (mrtm.security.returncodes): a mistyped code is caught, never someone else's,
and the pseudonym on the bus says nothing without the team key."""
import itertools

from mrtm.core.ids import ID
from mrtm.security.returncodes import (ALPHABET, LENGTH, ReturnCodes, check_character,
                                       is_returning, new_code, parse, show)


def test_a_code_reads_back_however_it_is_typed():
    code = new_code()
    assert len(code) == LENGTH + 1 and set(code) <= set(ALPHABET)
    shown = show(code)
    assert shown == f"{code[:-1]}-{code[-1]}"
    for typed in (shown, shown.lower(), f"  {code[:3]} {code[3:]} ", code):
        assert parse(typed) == code


def test_every_single_mistyped_character_and_every_swap_of_neighbours_is_caught():
    # but 2 and Z swapped (values 0 and 31), as Luhn's 0 and 9 in base 10
    for _ in range(50):
        code = new_code()
        for i, wrong in itertools.product(range(len(code)), ALPHABET):
            if wrong != code[i]:
                assert parse(code[:i] + wrong + code[i + 1:]) is None, (code, i, wrong)
        for i in range(len(code) - 1):
            if code[i] != code[i + 1] and {code[i], code[i + 1]} != {"2", "Z"}:
                swapped = code[:i] + code[i + 1] + code[i] + code[i + 2:]
                assert parse(swapped) is None, (code, i)


def test_the_one_swap_not_seen_is_2_and_z():
    body = "2Z4462"
    code = body + check_character(body)
    assert parse("Z2" + code[2:]) == "Z2" + code[2:]


def test_what_is_no_code_is_none():
    for typed in ("", "K7Q2M9", "K7Q2M9XX1", "K7Q2M0-X", "OIOIOI-O", "k7q2m9-!"):
        assert parse(typed) is None
    assert check_character("222222") in ALPHABET


def test_the_pseudonym_is_the_codes_under_one_team_key_only():
    code = new_code()
    ours, theirs = ReturnCodes(b"k" * 32), ReturnCodes(b"x" * 32)
    p = ours.pseudonym(code)
    assert p == ReturnCodes(b"k" * 32).pseudonym(code) and p != theirs.pseudonym(code)
    assert ID.fullmatch(p) and is_returning(p) and not is_returning("v-0123456789abcdef")
    assert code not in p and code.lower() not in p
    assert ours.pseudonym(new_code()) != p
