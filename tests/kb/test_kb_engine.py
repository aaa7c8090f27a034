"""The incremental engine on its own (mrtm.kb.engine): filters placed once their variables
are bound, deletions that leave no trace in any index, the base load firing the rules on
the facts it is told to, and an insert that fails half-way rolled back."""
from __future__ import annotations

import pytest
from rdflib import Literal, URIRef

from mrtm.kb.engine import Engine
from mrtm.kb.rules import Atom, Builtin, Rule, Var
from mrtm.kb.vocab import RDF

N = "http://example.org/e#"
P, Q, R, A = (URIRef(N + n) for n in ("p", "q", "r", "A"))
a, b, c = (URIRef(N + n) for n in ("a", "b", "c"))
x, y, z = Var("x"), Var("y"), Var("z")


def test_a_filter_on_every_variable_of_the_trigger_still_filters():
    # p(x, y), x != y -> q(x, y): the trigger binds both variables before any other atom
    engine = Engine([Rule("ne", (Atom(x, P, y),), (Atom(x, Q, y),),
                          (Builtin("notEqual", (x, y)),))])
    engine.insert([(a, P, a), (a, P, b)])
    assert engine.inferred() == {(a, Q, b)}


def test_a_deleted_fact_is_gone_from_every_index():
    # A(x), p(y, z) -> r(x, y): joining p with nothing bound reads the predicate index
    engine = Engine([Rule("cross", (Atom(x, RDF.type, A), Atom(y, P, z)), (Atom(x, R, y),))])
    engine.insert([(b, P, c)])
    assert engine.delete([(b, P, c)]) == [(b, P, c)]
    assert engine.objects(b, P) == set() and engine.subjects(P, c) == set()
    engine.insert([(a, RDF.type, A)])
    assert engine.inferred() == set()
    assert engine.subjects(Q, c) == set() and engine.objects(c, Q) == set()   # never seen


def test_the_base_load_fires_the_rules_on_what_it_is_told_to():
    engine = Engine([Rule("pq", (Atom(x, P, y),), (Atom(y, Q, x),))])
    base = [(a, P, b), (b, P, c)]
    assert engine.load_base(base, fire=[(a, P, b)]) == [(b, Q, a)]
    assert engine.asserted == set(base) and (c, Q, b) not in engine.facts
    assert Engine([]).load_base(base) == []


def test_an_insert_that_fails_half_way_changes_nothing():
    engine = Engine([Rule("pq", (Atom(x, P, y),), (Atom(y, Q, x),))])
    engine.insert([(a, P, a)])
    before = (set(engine.facts), set(engine.asserted))

    def facts():
        yield (b, P, c)
        raise RuntimeError("the source broke")

    with pytest.raises(RuntimeError, match="the source broke"):
        engine.insert(facts())
    assert (engine.facts, engine.asserted) == before
    assert engine.objects(b, P) == set()


def test_joins_from_the_object_from_nothing_and_on_one_variable_twice():
    engine = Engine([
        Rule("by-object", (Atom(x, RDF.type, A), Atom(y, P, x)), (Atom(y, R, x),)),
        Rule("loop", (Atom(x, RDF.type, A), Atom(y, Q, y)), (Atom(x, R, y),)),
        Rule("constant", (Atom(x, RDF.type, A), Atom(a, Q, y)), (Atom(y, R, x),)),
    ])
    engine.insert([(b, P, a), (c, P, b), (c, Q, c), (b, Q, a), (a, Q, b)])
    engine.insert([(a, RDF.type, A)])
    # by-object: p(?, a) is b; loop: only c has q(c, c); constant: q(a, ?) is b
    assert engine.inferred() == {(b, R, a), (a, R, c)}
    engine.insert([(b, RDF.type, A)])
    assert {(c, R, b), (b, R, c), (b, R, b)} <= engine.inferred()


def test_every_rule_a_fact_triggers_is_tried():
    engine = Engine([Rule("only-a", (Atom(a, P, y),), (Atom(y, Q, y),)),   # fails to unify
                     Rule("any", (Atom(x, P, y),), (Atom(x, R, y),)),
                     Rule("to-a", (Atom(x, P, y),), (Atom(a, Q, x),))])      # a constant head
    engine.insert([(b, P, c)])
    assert engine.inferred() == {(b, R, c), (a, Q, b)}


def test_nothing_is_said_about_a_literal():
    engine = Engine([Rule("back", (Atom(x, P, y),), (Atom(y, Q, x),))])
    engine.insert([(a, P, Literal("a name"))])
    assert engine.inferred() == set()


def test_a_filter_waits_for_variables_bound_by_different_atoms():
    # A(x), p(x, y), q(z, w), y = z -> r(x, w): y is bound by p, z by q
    w, d, e = Var("w"), URIRef(N + "d"), URIRef(N + "e")
    engine = Engine([Rule("join", (Atom(x, RDF.type, A), Atom(x, P, y), Atom(z, Q, w)),
                          (Atom(x, R, w),), (Builtin("equal", (y, z)),))])
    engine.insert([(a, P, b), (c, Q, d), (b, Q, e)])
    engine.insert([(a, RDF.type, A)])
    assert engine.inferred() == {(a, R, e)}


def test_a_join_on_a_property_nothing_has_yet_finds_nothing():
    S = URIRef(N + "s")
    engine = Engine([Rule("cross", (Atom(x, RDF.type, A), Atom(y, S, z)), (Atom(x, R, y),))])
    engine.insert([(a, RDF.type, A)])
    assert engine.inferred() == set()
    engine.insert([(b, S, c)])
    assert engine.inferred() == {(a, R, b)}


@pytest.mark.parametrize("first", [Atom(y, P, x),            # joined from the object
                                   Atom(y, P, y),            # from nothing, one variable
                                   Atom(y, P, Var("w"))])    # from nothing, two
def test_a_filter_on_a_variable_bound_after_the_first_join(first):
    # A(x), <first>, q(y, z), z = d -> r(x, z): the filter needs q's z, bound last
    d = URIRef(N + "d")
    engine = Engine([Rule("chain", (Atom(x, RDF.type, A), first, Atom(y, Q, z)),
                          (Atom(x, R, z),), (Builtin("equal", (z, d)),))])
    engine.insert([(b, P, a), (b, P, b), (b, Q, d), (b, Q, c)])
    engine.insert([(a, RDF.type, A)])
    assert engine.inferred() == {(a, R, d)}


def test_a_filter_compares_an_individual_by_the_text_of_its_iri():
    # literals by value, other terms by text (mrtm.kb.rules.literal_value)
    engine = Engine([Rule("named", (Atom(x, P, y),), (Atom(x, Q, y),),
                          (Builtin("equal", (x, Literal(N + "a"))),))])
    engine.insert([(a, P, b), (b, P, c)])
    assert engine.inferred() == {(a, Q, b)}
