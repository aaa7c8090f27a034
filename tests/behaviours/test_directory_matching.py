"""Directory.people2office matches names as a receptionist hears them; several candidates
come back as Ambiguous (code 13) through the same call, an unknown name as NotFound."""
import time

import pytest

from mrtm.behaviours.directory import MAX_CANDIDATES, Directory, fold
from mrtm.core.errors import (Ambiguous, BadArguments, ConfigError, NotFound, error_from_code,
                              status_of)
from mrtm.paths import config_path

SHIPPED = Directory.load(config_path("directory.yaml"))


@pytest.mark.parametrize("name, office", [
    ("Manuela Veloso", "Office-7002"),          # the whole name
    ("  manuela   VELOSO ", "Office-7002"),     # letter case and spacing
    ("Carlos Agüero", "Office-5005"),           # accents (the table has "Aguero")
    ("manuela", "Office-7002"),                 # a unique first name
    ("Veloso", "Office-7002"),                  # a surname
    ("Veloso, Manuela", "Office-7002"),         # in another order
    ("M. Veloso", "Office-7002"),               # an initial
    ("Prof. Simmons", "Office-3001"),           # a title
    ("Manuel", "Office-4010"),                  # a whole first name beats a longer one
    ("Hristo", "Office-7001"),                  # the start of a name
    ("Manuela Velosso", "Office-7002"),         # a close spelling
    ("Simons", "Office-3001"),
    ("Ana Hristoskova", "Office-7001"),
    ("Reed Simmons", "Office-3001"),
])
def test_a_name_as_a_visitor_gives_it_finds_the_person(name, office):
    assert SHIPPED.people2office(name)["office"] == office


@pytest.mark.parametrize("name", ["Manu", "Manuell"])
def test_several_candidates_are_offered_best_first(name):
    with pytest.raises(Ambiguous) as caught:
        SHIPPED.people2office(name)
    exc = caught.value
    assert exc.code == 13 and isinstance(exc, NotFound)
    assert exc.candidates == ["Manuel Ruiz", "Manuela Veloso"]
    assert str(exc) == 'Did you mean "Manuel Ruiz" or "Manuela Veloso"?'


def test_the_candidates_travel_in_the_reply_and_read_back_on_the_caller_side():
    with pytest.raises(Ambiguous) as caught:
        SHIPPED.people2office("manu")
    code, text = status_of(caught.value)                # what the provider's reply carries
    back = error_from_code(code, text)                  # what the caller raises
    assert type(back) is Ambiguous and back.candidates == ["Manuel Ruiz", "Manuela Veloso"]


def test_a_shared_first_name_offers_everyone_who_has_it():
    d = Directory({f"Anna {s}": f"Office-10{i:02d}" for i, s in enumerate(
        ["Berg", "Cole", "Diaz", "Egan", "Ford", "Gray", "Hall"], 1)})
    with pytest.raises(Ambiguous) as caught:
        d.people2office("anna")
    assert caught.value.candidates == ["Anna Berg", "Anna Cole", "Anna Diaz", "Anna Egan",
                                       "Anna Ford"][:MAX_CANDIDATES]
    assert d.people2office("Anna Gray") == {"office": "Office-1006", "person": "Anna Gray"}
    assert d.people2office("gray") == {"office": "Office-1006", "person": "Anna Gray"}


@pytest.mark.parametrize("name", ["Nobody", "Smith", "Bob", "an", "Manuela Smith"])
def test_an_unknown_name_is_still_a_clear_not_found(name):
    with pytest.raises(NotFound) as caught:
        SHIPPED.people2office(name)
    assert type(caught.value) is NotFound and caught.value.code == 12
    assert str(caught.value) == f"No one called {name!r} is in the directory."


def test_an_empty_name_is_bad_arguments_and_a_huge_one_is_looked_up_whole():
    with pytest.raises(BadArguments):
        SHIPPED.people2office("   ")
    start = time.perf_counter()
    with pytest.raises(NotFound, match=r"more characters\)' is in the directory"):
        SHIPPED.people2office("manuela " * 2500)
    assert time.perf_counter() - start < 0.5


def test_fold():
    assert fold("  O'Brien-Smith, Dr.  ") == "obrien smith dr"
    assert fold("ÁNGEL  Pérez") == "angel perez"


@pytest.mark.parametrize("offices, problem", [
    ({"Ann Lee": "Office-1001", "ann  LEE": "Office-1002"}, "are one name"),
    ({'Ann "Nan" Lee': "Office-1001"}, "no double quote"),
    ({"...": "Office-1001"}, "needs letters"),
])
def test_a_table_the_matching_cannot_serve_is_refused_at_load(tmp_path, offices, problem):
    import yaml
    table = tmp_path / "directory.yaml"
    table.write_text(yaml.safe_dump({"offices": offices}))
    with pytest.raises(ConfigError, match=f"{table}: offices: .*{problem}"):
        Directory.load(table)
