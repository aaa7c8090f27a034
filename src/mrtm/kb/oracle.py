"""The test oracle: the rules as SPARQL updates, run over the whole graph to a fixpoint.

``rule_to_sparql`` translates a SWRL ``Rule`` to ``INSERT ... WHERE ...`` (the reasoning
benchmark's baseline uses it); the OWL RL axioms that the engine compiles are written here
once more as generic SPARQL over the ontology's triples. ``closure`` applies them and the
SWRL updates it is given until nothing changes: slow, simple, and independent of the
engine's indexing and delta logic (the tests give it SWRL rules read without the engine's
compiler, tests/kb/swrl_sparql.py).
"""
from __future__ import annotations

import logging
from collections.abc import Iterable

from rdflib import Graph, Literal, URIRef

from mrtm.kb.rules import Atom, Rule, Var
from mrtm.kb.vocab import RDF

log = logging.getLogger(__name__)

__all__ = ["rule_to_sparql", "OWL_SPARQL", "closure"]

_MATH_OPS = {"add": "+", "subtract": "-", "multiply": "*", "divide": "/"}
_FILTER_OPS = {"equal": "=", "notEqual": "!=", "lessThan": "<", "lessThanOrEqual": "<=",
               "greaterThan": ">", "greaterThanOrEqual": ">="}


def _t(term) -> str:
    if isinstance(term, Var):
        return "?" + term.name
    if isinstance(term, (URIRef, Literal)):
        return term.n3()
    raise ValueError(f"cannot write {term!r} in SPARQL")


def _triple(a: Atom) -> str:
    return f"{_t(a.s)} {_t(a.p)} {_t(a.o)} ."


def rule_to_sparql(rule: Rule) -> str:
    """``INSERT { head } WHERE { body }``; property atoms first, then class atoms."""
    props = [a for a in rule.body if a.p != RDF.type]
    classes = [a for a in rule.body if a.p == RDF.type]
    where = [_triple(a) for a in props + classes]
    bound = set().union(*(a.vars() for a in rule.body))
    pending = list(rule.filters)
    while pending:          # in the order their arguments are bound (Rule.check: they are)
        f = next(f for f in pending if f.needs() <= bound)
        pending.remove(f)
        if f.op in _MATH_OPS:
            value = "(" + f" {_MATH_OPS[f.op]} ".join(_t(x) for x in f.args[1:]) + ")"
            if f.binds() - bound:
                where.append(f"BIND({value} AS {_t(f.args[0])})")
                bound |= f.binds()
            else:
                where.append(f"FILTER({_t(f.args[0])} = {value})")
            continue
        a, b = (_t(x) for x in f.args)
        where.append(f"FILTER({a} {_FILTER_OPS[f.op]} {b})")
    for h in rule.head:
        if isinstance(h.s, Var):
            where.append(f"FILTER(!isLiteral({_t(h.s)}))")
    head = " ".join(_triple(h) for h in rule.head)
    return f"INSERT {{ {head} }} WHERE {{ {' '.join(where)} }}"


_PREFIXES = """PREFIX rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#>
PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
PREFIX owl: <http://www.w3.org/2002/07/owl#>
PREFIX xsd: <http://www.w3.org/2001/XMLSchema#>
"""
_CLASS = "FILTER(?d NOT IN (owl:Thing, rdfs:Resource))"
_NOT_DATATYPE = ("FILTER(?d != rdfs:Literal && !STRSTARTS(STR(?d), STR(xsd:)) "
                 "&& NOT EXISTS { ?d a rdfs:Datatype })")

OWL_SPARQL = [_PREFIXES + q for q in (
    f"INSERT {{ ?x a ?d }} WHERE {{ ?c rdfs:subClassOf ?d . ?x a ?c . FILTER(?c != ?d) "
    f"{_CLASS} {_NOT_DATATYPE} }}",
    "INSERT { ?x a ?d } WHERE { { ?c owl:equivalentClass ?d } UNION { ?d owl:equivalentClass ?c } "
    "?x a ?c . FILTER(?c != ?d) }",
    "INSERT { ?x ?q ?y } WHERE { ?p rdfs:subPropertyOf ?q . ?x ?p ?y . FILTER(?p != ?q) }",
    "INSERT { ?x ?q ?y } WHERE { { ?p owl:equivalentProperty ?q } UNION "
    "{ ?q owl:equivalentProperty ?p } ?x ?p ?y . FILTER(?p != ?q) }",
    f"INSERT {{ ?x a ?d }} WHERE {{ ?p rdfs:domain ?d . ?x ?p ?y . {_CLASS} }}",
    f"INSERT {{ ?y a ?d }} WHERE {{ ?p rdfs:range ?d . ?x ?p ?y . FILTER(!isLiteral(?y)) "
    f"{_CLASS} {_NOT_DATATYPE} }}",
    "INSERT { ?y ?q ?x } WHERE { { ?p owl:inverseOf ?q } UNION { ?q owl:inverseOf ?p } "
    "?x ?p ?y . FILTER(!isLiteral(?y)) }",
    "INSERT { ?y ?p ?x } WHERE { ?p a owl:SymmetricProperty . ?x ?p ?y . "
    "FILTER(!isLiteral(?y)) }",
    "INSERT { ?x ?p ?z } WHERE { ?p a owl:TransitiveProperty . ?x ?p ?y . ?y ?p ?z . }",
    "INSERT { ?x ?p ?v } WHERE { ?r owl:hasValue ?v ; owl:onProperty ?p . ?x a ?r . }",
    "INSERT { ?x a ?r } WHERE { ?r owl:hasValue ?v ; owl:onProperty ?p . ?x ?p ?v . }",
    "INSERT { ?x a ?r } WHERE { ?r owl:someValuesFrom ?d ; owl:onProperty ?p . ?x ?p ?y . "
    "?y a ?d . FILTER(?d != owl:Thing) }",
    "INSERT { ?x a ?r } WHERE { ?r owl:someValuesFrom owl:Thing ; owl:onProperty ?p . "
    "?x ?p ?y . }",
    f"INSERT {{ ?y a ?d }} WHERE {{ ?r owl:allValuesFrom ?d ; owl:onProperty ?p . ?x a ?r . "
    f"?x ?p ?y . {_NOT_DATATYPE} }}",
    "INSERT { ?x a ?m } WHERE { ?c owl:intersectionOf/rdf:rest*/rdf:first ?m . ?x a ?c . }",
    "INSERT { ?x a ?c } WHERE { ?c owl:unionOf/rdf:rest*/rdf:first ?m . ?x a ?m . }",
)]
"""The OWL RL instance rules that ``mrtm.kb.rules.owl_rules`` compiles (minus
intersection membership and property chains), as generic SPARQL."""


def closure(triples: Iterable[tuple], rules: Iterable[str], owl: bool = True,
            max_rounds: int = 50) -> set[tuple]:
    """Every triple entailed by ``triples`` under the SWRL ``rules``, given as SPARQL
    updates (the tests write theirs without the engine's compiler), and the OWL templates
    when ``owl``, by running the updates until nothing changes."""
    g = Graph()
    for t in triples:
        g.add(t)
    updates = (OWL_SPARQL if owl else []) + list(rules)
    for _ in range(max_rounds):
        size = len(g)
        for update in updates:
            g.update(update)
        if len(g) == size:
            return set(g)
    raise RuntimeError(f"no fixpoint after {max_rounds} rounds")
