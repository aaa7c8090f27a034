"""Rules as triple patterns: SWRL rules read from the ontology, OWL RL axioms compiled.

A ``Rule`` is a conjunction of triple ``Atom`` s (and SWRL ``Builtin`` s: comparisons, and
the math built-ins add, subtract, multiply, divide, whose first argument is the result and
may be a variable they bind) implying triple atoms. ``swrl_rules(graph)`` reads every ``swrl:Imp`` of a graph; ``owl_rules(graph)``
turns the instance-level OWL RL rules that the (closed) ontology instantiates into rules
of the same form: subclasses, subproperties, domains, ranges, inverses, symmetric and
transitive properties, property chains, hasValue, some/allValuesFrom, intersection and
union classes.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.collection import Collection

from mrtm.kb.errors import RuleError
from mrtm.kb.vocab import OWL, RDF, RDFS, SWRL, SWRLB, XSD

log = logging.getLogger(__name__)

__all__ = ["Var", "Atom", "Builtin", "Rule", "swrl_rules", "owl_rules", "COMPARISONS", "MATH",
           "math_result"]


class Var(str):
    """A rule variable: a str (its name), so that the joins keyed by variables hash and
    compare at C speed. Never mixed with RDF terms in one dict: a Literal of the same
    text would compare equal."""
    __slots__ = ()

    @property
    def name(self) -> str:
        return str(self)

    def __repr__(self) -> str:
        return "?" + self


@dataclass(frozen=True)
class Atom:
    """A triple pattern; each position is a ``Var`` or an RDF term (predicate: a term)."""
    s: object
    p: URIRef
    o: object

    def vars(self) -> set[Var]:
        return {t for t in (self.s, self.o) if isinstance(t, Var)}


@dataclass(frozen=True)
class Builtin:
    """A SWRL built-in: a comparison (swrlb:equal, lessThan ...) of two arguments, or a math
    built-in (swrlb:add ...) whose first argument is the result of the others."""
    op: str
    args: tuple

    def vars(self) -> set[Var]:
        return {t for t in self.args if isinstance(t, Var)}

    def needs(self) -> set[Var]:
        """The variables that must be bound before it is evaluated."""
        return {t for t in (self.args[1:] if self.op in MATH else self.args)
                if isinstance(t, Var)}

    def binds(self) -> set[Var]:
        """The variable it may bind: a math built-in's result."""
        return {self.args[0]} if self.op in MATH and isinstance(self.args[0], Var) else set()


@dataclass(frozen=True)
class Rule:
    """``body`` atoms and ``filters`` imply ``head`` atoms."""
    name: str
    body: tuple[Atom, ...]
    head: tuple[Atom, ...]
    filters: tuple[Builtin, ...] = ()

    def check(self) -> None:
        """Raise RuleError unless every head and built-in variable is bound by the body's
        atoms, or by a math built-in whose own arguments are."""
        bound = set().union(*(a.vars() for a in self.body))
        pending = list(self.filters)
        while pending:
            ready = [f for f in pending if f.needs() <= bound]
            if not ready:
                f = pending[0]
                free = f.needs() - bound
                raise RuleError(f"rule {self.name}: variable(s) {sorted(v.name for v in free)} "
                                f"of {f} not bound by the body")
            for f in ready:
                bound |= f.binds()
                pending.remove(f)
        for item in self.head:
            free = item.vars() - bound
            if free:
                raise RuleError(f"rule {self.name}: variable(s) {sorted(v.name for v in free)} "
                                f"of {item} not bound by the body")
        if not self.body:
            raise RuleError(f"rule {self.name}: empty body")


COMPARISONS = ("equal", "notEqual", "lessThan", "lessThanOrEqual", "greaterThan",
               "greaterThanOrEqual")
#: The math built-ins (SWRL's swrlb namespace): the first argument is the sum, difference,
#: product or quotient of the others (add and multiply take two or more, the others two).
MATH = ("add", "subtract", "multiply", "divide")
_ARITY = {**{op: (2, 2) for op in COMPARISONS}, "add": (3, None), "multiply": (3, None),
          "subtract": (3, 3), "divide": (3, 3)}


def _term(graph: Graph, node, rule: str):
    if (node, RDF.type, SWRL.Variable) in graph or str(node).startswith("urn:swrl"):
        name = str(node).rsplit("#", 1)[-1].rsplit("/", 1)[-1].rsplit(":", 1)[-1]
        return Var(name)
    if isinstance(node, BNode):
        raise RuleError(f"rule {rule}: blank node {node} used as an argument")
    return node


def _one(graph: Graph, node, prop, rule: str):
    value = graph.value(node, prop)
    if value is None:
        raise RuleError(f"rule {rule}: atom {node} has no {prop.n3(graph.namespace_manager)}")
    return value


def _atom(graph: Graph, node, rule: str):
    kinds = set(graph.objects(node, RDF.type))
    if SWRL.ClassAtom in kinds:
        return Atom(_term(graph, _one(graph, node, SWRL.argument1, rule), rule), RDF.type,
                    _one(graph, node, SWRL.classPredicate, rule))
    if SWRL.IndividualPropertyAtom in kinds or SWRL.DatavaluedPropertyAtom in kinds:
        return Atom(_term(graph, _one(graph, node, SWRL.argument1, rule), rule),
                    _one(graph, node, SWRL.propertyPredicate, rule),
                    _term(graph, _one(graph, node, SWRL.argument2, rule), rule))
    if SWRL.SameIndividualAtom in kinds or SWRL.DifferentIndividualsAtom in kinds:
        op = "equal" if SWRL.SameIndividualAtom in kinds else "notEqual"
        return Builtin(op, (_term(graph, _one(graph, node, SWRL.argument1, rule), rule),
                            _term(graph, _one(graph, node, SWRL.argument2, rule), rule)))
    if SWRL.BuiltinAtom in kinds:
        builtin = _one(graph, node, SWRL.builtin, rule)
        op = str(builtin).rsplit("#", 1)[-1]
        if not str(builtin).startswith(str(SWRLB)) or op not in _ARITY:
            raise RuleError(f"rule {rule}: built-in {builtin} is not supported "
                            f"(supported: swrlb:{', swrlb:'.join(_ARITY)})")
        args_node = _one(graph, node, SWRL.arguments, rule)
        args = tuple(_term(graph, a, rule) for a in Collection(graph, args_node))
        least, most = _ARITY[op]
        if len(args) < least or (most is not None and len(args) > most):
            want = f"{least}" if least == most else f"at least {least}"
            raise RuleError(f"rule {rule}: swrlb:{op} needs {want} arguments, got {len(args)}")
        return Builtin(op, args)
    raise RuleError(f"rule {rule}: atom {node} of type {sorted(map(str, kinds))} is not supported")


def _rule_name(graph: Graph, imp, index: int) -> str:
    label = graph.value(imp, RDFS.label)
    if label is not None:
        return str(label)
    return str(imp) if isinstance(imp, URIRef) else f"swrl-rule-{index}"


def swrl_rules(graph: Graph) -> list[Rule]:
    """Every ``swrl:Imp`` of ``graph`` as a Rule, in a stable order; RuleError if one is bad."""
    imps = sorted(set(graph.subjects(RDF.type, SWRL.Imp)),
                  key=lambda i: (str(graph.value(i, RDFS.label) or ""), str(i)))
    rules = []
    for index, imp in enumerate(imps):
        name = _rule_name(graph, imp, index)
        parts = {}
        for side, prop in (("body", SWRL.body), ("head", SWRL.head)):
            lst = graph.value(imp, prop)
            parts[side] = [] if lst is None or lst == RDF.nil else [
                _atom(graph, n, name) for n in Collection(graph, lst)]
        body = tuple(a for a in parts["body"] if isinstance(a, Atom))
        filters = tuple(a for a in parts["body"] if isinstance(a, Builtin))
        if any(isinstance(a, Builtin) for a in parts["head"]):
            raise RuleError(f"rule {name}: built-ins are not allowed in the head")
        rule = Rule(name, body, tuple(parts["head"]), filters)
        rule.check()
        rules.append(rule)
    log.debug("read %d SWRL rules", len(rules))
    return rules


_X, _Y, _Z = Var("x"), Var("y"), Var("z")
_TOP = (OWL.Thing, RDFS.Resource)


def _is_datatype(graph: Graph, cls) -> bool:
    return (str(cls).startswith(str(XSD)) or cls == RDFS.Literal
            or (cls, RDF.type, RDFS.Datatype) in graph)


def _list(graph: Graph, node) -> list:
    return list(Collection(graph, node)) if node is not None else []


def owl_rules(graph: Graph) -> list[Rule]:
    """The instance-level OWL RL rules instantiated by the axioms of ``graph``."""
    out: dict[tuple, Rule] = {}

    def add(name, body, head):
        key = (body, head)
        if key not in out:
            out[key] = Rule(name, body, head)

    t = RDF.type
    for c, d in graph.subject_objects(RDFS.subClassOf):
        if c != d and d not in _TOP and not _is_datatype(graph, d):
            add("cax-sco", (Atom(_X, t, c),), (Atom(_X, t, d),))
    for c, d in graph.subject_objects(OWL.equivalentClass):
        if c != d:
            add("cax-eqc1", (Atom(_X, t, c),), (Atom(_X, t, d),))
            add("cax-eqc2", (Atom(_X, t, d),), (Atom(_X, t, c),))
    for p, q in graph.subject_objects(RDFS.subPropertyOf):
        if p != q:
            add("prp-spo1", (Atom(_X, p, _Y),), (Atom(_X, q, _Y),))
    for p, q in graph.subject_objects(OWL.equivalentProperty):
        if p != q:
            add("prp-eqp1", (Atom(_X, p, _Y),), (Atom(_X, q, _Y),))
            add("prp-eqp2", (Atom(_X, q, _Y),), (Atom(_X, p, _Y),))
    for p, c in graph.subject_objects(RDFS.domain):
        if c not in _TOP:
            add("prp-dom", (Atom(_X, p, _Y),), (Atom(_X, t, c),))
    for p, c in graph.subject_objects(RDFS.range):
        if c not in _TOP and not _is_datatype(graph, c):
            add("prp-rng", (Atom(_X, p, _Y),), (Atom(_Y, t, c),))
    for p, q in graph.subject_objects(OWL.inverseOf):
        add("prp-inv1", (Atom(_X, p, _Y),), (Atom(_Y, q, _X),))
        add("prp-inv2", (Atom(_X, q, _Y),), (Atom(_Y, p, _X),))
    for p in graph.subjects(t, OWL.SymmetricProperty):
        add("prp-symp", (Atom(_X, p, _Y),), (Atom(_Y, p, _X),))
    for p in graph.subjects(t, OWL.TransitiveProperty):
        add("prp-trp", (Atom(_X, p, _Y), Atom(_Y, p, _Z)), (Atom(_X, p, _Z),))
    for q, chain in graph.subject_objects(OWL.propertyChainAxiom):
        props = _list(graph, chain)
        if props:
            vs = [Var(f"u{i}") for i in range(len(props) + 1)]
            body = tuple(Atom(vs[i], p, vs[i + 1]) for i, p in enumerate(props))
            add("prp-spo2", body, (Atom(vs[0], q, vs[-1]),))
    for r in graph.subjects(OWL.onProperty, None):
        p = graph.value(r, OWL.onProperty)
        v = graph.value(r, OWL.hasValue)
        if v is not None:
            add("cls-hv1", (Atom(_X, t, r),), (Atom(_X, p, v),))
            add("cls-hv2", (Atom(_X, p, v),), (Atom(_X, t, r),))
        some = graph.value(r, OWL.someValuesFrom)
        if some is not None:
            if some == OWL.Thing:
                add("cls-svf2", (Atom(_X, p, _Y),), (Atom(_X, t, r),))
            else:
                add("cls-svf1", (Atom(_X, p, _Y), Atom(_Y, t, some)), (Atom(_X, t, r),))
        every = graph.value(r, OWL.allValuesFrom)
        if every is not None and not _is_datatype(graph, every):
            add("cls-avf", (Atom(_X, t, r), Atom(_X, p, _Y)), (Atom(_Y, t, every),))
    for c, lst in graph.subject_objects(OWL.intersectionOf):
        members = _list(graph, lst)
        if members:
            add("cls-int1", tuple(Atom(_X, t, m) for m in members), (Atom(_X, t, c),))
            for m in members:
                add("cls-int2", (Atom(_X, t, c),), (Atom(_X, t, m),))
    for c, lst in graph.subject_objects(OWL.unionOf):
        for m in _list(graph, lst):
            add("cls-uni", (Atom(_X, t, m),), (Atom(_X, t, c),))
    unsupported = [p for p in (OWL.sameAs, OWL.FunctionalProperty,
                               OWL.InverseFunctionalProperty, OWL.hasKey)
                   if any(graph.triples((None, None, p))) or any(graph.triples((None, p, None)))]
    if unsupported:
        log.info("not compiled for incremental reasoning (owlrl baseline only): %s",
                 ", ".join(str(u) for u in unsupported))
    rules = list(out.values())
    for rule in rules:
        rule.check()
    return rules


def literal_value(term):
    """A Python value to compare a term with (literals by value, other terms by text)."""
    return term.toPython() if isinstance(term, Literal) else str(term)


def _number(term):
    """The numeric value of a literal (Decimal, int or float), else None."""
    if not isinstance(term, Literal) or isinstance(term.toPython(), bool):
        return None
    value = term.toPython()
    return value if isinstance(value, (int, float, Decimal)) else None


def math_result(op: str, terms) -> Literal | None:
    """The literal a math built-in computes from its input terms; None when one is not a
    number or the quotient has no value (division by zero): the built-in then does not
    hold. Integers give integers (divide: a decimal), a double makes it a double, else a
    decimal, as XPath's numeric operators do."""
    values = [_number(t) for t in terms]
    if any(v is None for v in values):
        return None
    if any(isinstance(v, float) for v in values):
        values = [float(v) for v in values]
    elif any(isinstance(v, Decimal) for v in values) or op == "divide":
        values = [Decimal(v) for v in values]
    try:
        if op == "add":
            out = sum(values[1:], values[0])
        elif op == "multiply":
            out = values[0]
            for v in values[1:]:
                out = out * v
        elif op == "subtract":
            out = values[0] - values[1]
        else:
            out = values[0] / values[1]
    except (ZeroDivisionError, InvalidOperation):
        return None
    if isinstance(out, float):
        return Literal(out, datatype=XSD.double)
    if isinstance(out, Decimal):
        return Literal(out, datatype=XSD.decimal)
    return Literal(out, datatype=XSD.integer)
