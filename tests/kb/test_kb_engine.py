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


# -- what the mutation run left alive ----------------------------------------------------

def test_the_facts_view_holds_only_triples():
    engine = Engine([])
    engine.insert([(a, P, b)])
    assert (a, P, b) in engine.facts and (a, P, c) not in engine.facts
    assert "abc" not in engine.facts and (a, P) not in engine.facts and 3 not in engine.facts


def test_match_with_every_term_given_is_that_fact_or_nothing():
    engine = Engine([])
    engine.insert([(a, P, b), (a, Q, c)])
    assert list(engine.match(a, P, b)) == [(a, P, b)] and list(engine.match(a, P, c)) == []
    assert sorted(engine.match(a)) == sorted([(a, P, b), (a, Q, c)])
    assert list(engine.match(None, None, c)) == [(a, Q, c)]


def test_an_index_entry_that_empties_is_dropped():
    engine = Engine([Rule("pq", (Atom(x, P, y),), (Atom(y, Q, x),))])
    engine.insert([(a, P, b), (c, P, b), (a, R, c)])
    engine.delete([(a, P, b), (c, P, b), (a, R, c)])
    assert (engine._s, engine._po, engine._pk, len(engine.facts)) == ({}, {}, {}, 0)


def test_canonical_is_the_engines_own_object_for_an_equal_term():
    engine = Engine([])
    engine.insert([(a, P, b)])
    copy, new = URIRef(str(a)), URIRef(N + "new")
    assert copy is not a and engine.canonical(copy) is a
    assert engine.canonical(new) is new


def test_recanon_keeps_the_rules_terms_and_cleans_up_once_the_table_doubled():
    # A(x), p(x, y) -> q(x, y): A, rdf:type, p, q are the rule's (4 terms)
    engine = Engine([Rule("join", (Atom(x, RDF.type, A), Atom(x, P, y)), (Atom(x, Q, y),))])
    engine.recanon()                                 # the first clean-up: 4 terms kept
    s1, s2, o = URIRef(N + "s1"), URIRef(N + "s2"), URIRef(N + "o")
    engine.insert([(s1, R, o)])                      # 7 terms
    engine.delete([(s1, R, o)])
    engine.recanon()                                 # fewer than twice 4: kept
    assert engine.canonical(URIRef(str(s1))) is s1
    engine.insert([(s2, R, o)])                      # 8 terms: twice 4
    engine.delete([(s2, R, o)])
    engine.recanon()
    copy = URIRef(str(s1))
    assert engine.canonical(copy) is copy            # s1 gone from the table
    # the rule's own terms are still the engine's: a fact naming an equal copy joins
    engine.insert([(a, URIRef(str(RDF.type)), URIRef(str(A))), (a, URIRef(str(P)), b)])
    assert engine.inferred() == {(a, Q, b)}


def test_a_constant_that_spells_a_variables_name_is_a_constant():
    # y != "x": the literal "x" is not the variable ?x (variables are str, see rules.Var)
    engine = Engine([Rule("ne", (Atom(x, P, y),), (Atom(x, Q, y),),
                          (Builtin("notEqual", (y, Literal("x"))),))])
    engine.insert([(a, P, Literal("x")), (a, P, b)])
    assert engine.inferred() == {(a, Q, b)}


def test_a_batch_joins_its_trigger_with_what_was_there_and_what_comes_with_it():
    # A(x), p(y, z) -> r(x, y) from nothing bound: ten p-facts already there, ten more
    # queued with A(a) (left out of the join until their turn, never ending it)
    old = [(URIRef(N + f"old{i}"), P, c) for i in range(10)]
    new = [(URIRef(N + f"new{i}"), P, c) for i in range(10)]
    engine = Engine([Rule("cross", (Atom(x, RDF.type, A), Atom(y, P, z)), (Atom(x, R, y),))])
    engine.insert(old)
    engine.insert(new + [(a, RDF.type, A)])
    assert engine.inferred() == {(a, R, s) for s, _, _ in old + new}


def test_a_joined_rule_with_a_constant_head_subject_and_none_about_a_literal():
    engine = Engine([Rule("to-c", (Atom(x, RDF.type, A), Atom(x, P, y)), (Atom(c, Q, y),)),
                     Rule("back", (Atom(x, RDF.type, A), Atom(x, P, y)), (Atom(y, R, x),))])
    engine.insert([(a, RDF.type, A), (a, P, b), (a, P, Literal("v"))])
    assert engine.inferred() == {(c, Q, b), (c, Q, Literal("v")), (b, R, a)}


def test_a_fact_with_another_derivation_outlives_the_deletion_of_one():
    engine = Engine([Rule("pq", (Atom(x, P, y),), (Atom(x, Q, y),)),
                     Rule("rq", (Atom(x, R, y),), (Atom(x, Q, y),))])
    engine.insert([(a, P, b), (a, R, b)])
    assert engine.delete([(a, P, b)]) == [(a, P, b)]
    assert engine.inferred() == {(a, Q, b)}


def test_gone_terms_take_every_fact_naming_them_subject_or_object():
    # A(x), p(x, y) -> q(y, x), r(x, y): joined rules skip heads naming a gone term (the
    # index finds those, as subject or object); s(y, y) names none, so the rules take it
    S = URIRef(N + "s")
    engine = Engine([Rule("qr", (Atom(x, RDF.type, A), Atom(x, P, y)),
                          (Atom(y, Q, x), Atom(x, R, y))),
                     Rule("s", (Atom(x, RDF.type, A), Atom(x, P, y)), (Atom(y, S, y),))])
    engine.insert([(a, RDF.type, A), (a, P, b)])
    assert engine.inferred() == {(b, Q, a), (a, R, b), (b, S, b)}
    gone = engine.delete([(a, RDF.type, A), (a, P, b)], gone_terms={a})
    assert sorted(gone) == sorted([(a, RDF.type, A), (a, P, b), (b, Q, a), (a, R, b),
                                   (b, S, b)])
    assert len(engine.facts) == 0


def test_a_one_atom_rule_on_one_variable_twice_and_the_rules_after_it():
    # p(x, x) -> q(x, x) fires on a p-loop only; the next rule on p is tried all the same
    engine = Engine([Rule("loop", (Atom(x, P, x),), (Atom(x, Q, x),)),
                     Rule("any", (Atom(x, P, y),), (Atom(x, R, y),))])
    engine.insert([(a, P, b), (c, P, c)])
    assert engine.inferred() == {(c, Q, c), (a, R, b), (c, R, c)}


def test_a_head_whose_predicate_is_a_variable_derives_nothing():
    for body in ((Atom(x, P, y),), (Atom(x, RDF.type, A), Atom(x, P, y))):
        engine = Engine([Rule("varp", body, (Atom(x, y, x),))])
        engine.insert([(a, RDF.type, A), (a, P, Q)])
        assert engine.inferred() == set(), body


def test_the_engine_keeps_its_rules_names():
    rules = [Rule("pq", (Atom(x, P, y),), (Atom(y, Q, x),)),
             Rule("ne", (Atom(x, P, y),), (Atom(x, R, y),), (Builtin("notEqual", (x, y)),))]
    assert [(r.name, len(r.body), len(r.filters)) for r in Engine(rules).rules] == [
        ("pq", 1, 0), ("ne", 1, 1)]
