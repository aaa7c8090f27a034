import pytest

from mrtm.core import errors
from mrtm.core.errors import (OK, Busy, MrtmError, NoProvider, Overlap, ProviderFailed,
                              Timeout, UnknownPlace, BadArguments, error_from_code, status_of)


def _classes():
    return [getattr(errors, n) for n in errors.__all__
            if isinstance(getattr(errors, n), type)]


def test_every_error_is_an_mrtm_error_with_a_nonzero_code():
    for cls in _classes():
        assert issubclass(cls, MrtmError)
        assert isinstance(cls.code, int) and 0 < cls.code < 128   # fits the int8 status


def test_codes_are_unique_except_refinements_that_share_their_parents():
    seen = {}
    for cls in _classes():
        if cls.code in seen:
            assert issubclass(cls, seen[cls.code]) or issubclass(seen[cls.code], cls)
        seen.setdefault(cls.code, cls)


def test_codes_are_stable():
    # Codes travel in replies between robots built at different times: never renumber.
    assert [c.__name__ for c in sorted(set(errors._BY_CODE.values()), key=lambda c: c.code)] \
        == ["MrtmError", "UnknownInterface", "UnknownMethod", "NoProvider", "Timeout",
            "ProviderFailed", "BadArguments", "CatalogueMismatch", "Busy", "Overlap",
            "UnknownTask", "NotFound", "Ambiguous"]
    assert errors._BY_CODE[4] is NoProvider and errors._BY_CODE[10] is Overlap


@pytest.mark.parametrize("cls", sorted(set(errors._BY_CODE.values()), key=lambda c: c.code))
def test_error_from_code_round_trips(cls):
    exc = error_from_code(cls.code, "what went wrong")
    assert type(exc) is cls and str(exc) == "what went wrong" and exc.code == cls.code


def test_error_from_code_zero_is_not_an_error_and_unknown_keeps_its_code():
    with pytest.raises(ValueError):
        error_from_code(OK, "")
    exc = error_from_code(99, "from a newer robot")
    assert type(exc) is MrtmError and exc.code == 99


def test_status_of():
    assert status_of(NoProvider("no robot available for Escort.escort")) == \
        (4, "no robot available for Escort.escort")
    code, text = status_of(ZeroDivisionError("division by zero"))
    assert code == ProviderFailed.code and "ZeroDivisionError" in text


def test_refinements():
    assert issubclass(Overlap, Busy) and issubclass(UnknownPlace, BadArguments)
    assert UnknownPlace.code == BadArguments.code
    assert Overlap("x", conflict="cobot1:a-1").conflict == "cobot1:a-1"
    assert str(Timeout()) == "Timeout"
