"""Malformed Turtle and triples: an error naming the line or triple; the KB unchanged."""
from __future__ import annotations

import pytest
from rdflib import Literal

from mrtm.kb import GT, KbError, KbSyntaxError, QueryError
from mrtm.kb.vocab import DATA
from mrtm.core.errors import MrtmError

GOOD_THEN_BAD = """@prefix gt: <http://example.org/mrtm/guided_tour#> .
@prefix : <http://example.org/mrtm/data#> .
:Eve a gt:User .
:Eve gt:hasParticipant .
"""


def _state(kb):
    return set(kb.engine.facts), set(kb.engine.asserted), set(kb.graph)


def test_malformed_turtle_names_the_line_and_changes_nothing(example_kb, tmp_path):
    before = _state(example_kb)
    with pytest.raises(KbSyntaxError) as info:
        example_kb.load_turtle(GOOD_THEN_BAD, name="eve.ttl")
    assert info.value.line == 4 and "eve.ttl, line 4" in str(info.value)
    path = tmp_path / "eve.ttl"
    path.write_text(GOOD_THEN_BAD)
    with pytest.raises(KbError, match="line 4"):
        example_kb.load(path)
    assert _state(example_kb) == before
    assert (DATA.Eve, None, None) not in example_kb.graph


def test_a_malformed_triple_is_named_and_changes_nothing(example_kb):
    before = _state(example_kb)
    with pytest.raises(KbError, match="triple \"not-a-subject\" <http://example.org/mrtm/guided_tour#name>"):
        example_kb.add([(DATA.Eve, GT.hasKnowledge, DATA.Robotics_lab),
                        (Literal("not-a-subject"), GT.name, Literal("x"))])
    assert _state(example_kb) == before


def test_errors_are_one_family(example_kb):
    with pytest.raises(QueryError):
        example_kb.query("SELECT ?x WHERE { ?x ")
    with pytest.raises(QueryError, match="only SELECT"):
        example_kb.query("ASK { ?s ?p ?o }")
    with pytest.raises(KbError, match="no MobileRobot"):
        example_kb.robot("Anna")
    assert issubclass(KbError, MrtmError)


def test_the_ontology_cache_key_follows_the_rule_compiler(monkeypatch):
    # a compiler change must recompile: a stale pickle of other rule objects would load
    from mrtm.kb import tbox
    from mrtm.paths import ontology_path
    files = [ontology_path("guided_tour.ttl")]
    before = tbox.fingerprint(files)
    assert tbox.fingerprint(files) == before
    real = tbox._compiler_source
    monkeypatch.setattr(tbox, "_compiler_source", lambda: real() + b"# changed")
    assert tbox.fingerprint(files) != before
