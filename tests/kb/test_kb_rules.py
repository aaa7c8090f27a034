"""The rule compiler (mrtm.kb.rules) on every construct it compiles: each OWL RL instance
rule against the SPARQL oracle and against facts written out by hand, and each way a SWRL
rule can be wrong named in its error."""
from __future__ import annotations

import pytest
from rdflib import Graph, Literal, URIRef

from mrtm.kb import RuleError, oracle
from mrtm.kb.engine import Engine
from mrtm.kb.rules import Atom, Builtin, Rule, Var, owl_rules, swrl_rules
from mrtm.kb import vocab
from mrtm.kb.vocab import OWL, RDF

PREFIXES = """@prefix : <http://example.org/t#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix swrl: <http://www.w3.org/2003/11/swrl#> .
@prefix swrlb: <http://www.w3.org/2003/11/swrlb#> .
@prefix var: <urn:swrl:var#> .
"""
T = "http://example.org/t#"

#: one axiom of every kind the compiler turns into a rule, and individuals that use it
TBOX = PREFIXES + """
:Dog rdfs:subClassOf :Animal .  :Animal rdfs:subClassOf owl:Thing .
:Cat owl:equivalentClass :Feline .
:hasSon rdfs:subPropertyOf :hasChild .
:knows owl:equivalentProperty :acquaintedWith .
:teaches rdfs:domain :Teacher ; rdfs:range :Student .
:age rdfs:range xsd:integer .
:owns rdfs:range rdfs:Literal .
:parentOf owl:inverseOf :childOf .
:marriedTo a owl:SymmetricProperty .
:ancestorOf a owl:TransitiveProperty .
:uncleOf owl:propertyChainAxiom ( :brotherOf :parentOf ) .
:RedThing owl:onProperty :colour ; owl:hasValue :red .
:PetOwner owl:onProperty :hasPet ; owl:someValuesFrom :Animal .
:Busy owl:onProperty :does ; owl:someValuesFrom owl:Thing .
:CatLover owl:onProperty :loves ; owl:allValuesFrom :Cat .
:Tagged owl:onProperty :tag ; owl:allValuesFrom xsd:string .
:Puppy owl:intersectionOf ( :Dog :Young ) .
:Pet owl:unionOf ( :Dog :Cat ) .
"""
ABOX = PREFIXES + """
:rex a :Dog .  :tom a :Feline .  :bo :hasSon :al .  :ann :knows :bob .
:ms :teaches :kid .  :kid :age 9 .  :ann :owns "a boat" .
:pa :parentOf :al .  :ann :marriedTo :bob .
:g1 :ancestorOf :g2 .  :g2 :ancestorOf :g3 .  :ed :brotherOf :pa .
:car :colour :red .  :cup a :RedThing .  :sue :hasPet :rex .  :job :does :work .
:lia a :CatLover ; :loves :kit .  :box a :Tagged ; :tag :t1 .
:fido a :Dog , :Young .  :pup a :Puppy .
"""


def _facts(*texts):
    g = Graph()
    for text in texts:
        g.parse(data=text, format="turtle")
    return g


def _closure_by_engine():
    tbox, data = _facts(TBOX), _facts(TBOX, ABOX)
    engine = Engine(owl_rules(tbox))
    engine.insert(set(data))
    return engine, set(data)


def t(s, p, o):
    def term(x):
        if x == "a":
            return RDF.type
        return OWL[x[4:]] if x.startswith("owl:") else URIRef(T + x)
    return (term(s), term(p), term(o))


EXPECTED = [
    t("rex", "a", "Animal"), t("tom", "a", "Cat"), t("bo", "hasChild", "al"),
    t("ann", "acquaintedWith", "bob"), t("ms", "a", "Teacher"), t("kid", "a", "Student"),
    t("al", "childOf", "pa"), t("bob", "marriedTo", "ann"), t("g1", "ancestorOf", "g3"),
    t("ed", "uncleOf", "al"), t("cup", "colour", "red"), t("car", "a", "RedThing"),
    t("sue", "a", "PetOwner"), t("job", "a", "Busy"), t("kit", "a", "Cat"),
    t("fido", "a", "Puppy"), t("pup", "a", "Dog"), t("pup", "a", "Young"),
    t("rex", "a", "Pet"), t("tom", "a", "Pet"), t("kit", "a", "Pet"),
]
#: what the compiler must not infer: no class is made of a datatype, of owl:Thing or of a
#: literal; nothing points back from a literal
NOT_EXPECTED = [t("rex", "a", "owl:Thing"), (URIRef(T + "t1"), RDF.type, vocab.XSD.string),
                (URIRef(T + "pup"), RDF.type, OWL.Thing)]


def test_every_owl_construct_is_compiled_to_its_instance_rule():
    engine, _ = _closure_by_engine()
    missing = [f for f in EXPECTED if f not in engine.facts]
    assert missing == []
    assert not any(f in engine.facts for f in NOT_EXPECTED)
    assert not any(isinstance(s, Literal) for s, _, _ in engine.facts)
    names = {r.name for r in owl_rules(_facts(TBOX))}
    assert names == {"cax-sco", "cax-eqc1", "cax-eqc2", "prp-spo1", "prp-eqp1", "prp-eqp2",
                     "prp-dom", "prp-rng", "prp-inv1", "prp-inv2", "prp-symp", "prp-trp",
                     "prp-spo2", "cls-hv1", "cls-hv2", "cls-svf1", "cls-svf2", "cls-avf",
                     "cls-int1", "cls-int2", "cls-uni"}


#: OWL 2 RL's instance rules (W3C OWL 2 Profiles, tables 4-9) for each axiom of TBOX, as
#: (name, body, head); ?v are variables, "a" is rdf:type
OWL_RL = [
    ("cax-sco", ["?x a :Dog"], ["?x a :Animal"]),
    ("cax-eqc1", ["?x a :Cat"], ["?x a :Feline"]),
    ("cax-eqc2", ["?x a :Feline"], ["?x a :Cat"]),
    ("prp-spo1", ["?x :hasSon ?y"], ["?x :hasChild ?y"]),
    ("prp-eqp1", ["?x :knows ?y"], ["?x :acquaintedWith ?y"]),
    ("prp-eqp2", ["?x :acquaintedWith ?y"], ["?x :knows ?y"]),
    ("prp-dom", ["?x :teaches ?y"], ["?x a :Teacher"]),
    ("prp-rng", ["?x :teaches ?y"], ["?y a :Student"]),
    ("prp-inv1", ["?x :parentOf ?y"], ["?y :childOf ?x"]),
    ("prp-inv2", ["?x :childOf ?y"], ["?y :parentOf ?x"]),
    ("prp-symp", ["?x :marriedTo ?y"], ["?y :marriedTo ?x"]),
    ("prp-trp", ["?x :ancestorOf ?y", "?y :ancestorOf ?z"], ["?x :ancestorOf ?z"]),
    ("prp-spo2", ["?x :brotherOf ?y", "?y :parentOf ?z"], ["?x :uncleOf ?z"]),
    ("cls-hv1", ["?x a :RedThing"], ["?x :colour :red"]),
    ("cls-hv2", ["?x :colour :red"], ["?x a :RedThing"]),
    ("cls-svf1", ["?x :hasPet ?y", "?y a :Animal"], ["?x a :PetOwner"]),
    ("cls-svf2", ["?x :does ?y"], ["?x a :Busy"]),
    ("cls-avf", ["?x a :CatLover", "?x :loves ?y"], ["?y a :Cat"]),
    ("cls-int1", ["?x a :Dog", "?x a :Young"], ["?x a :Puppy"]),
    ("cls-int2", ["?x a :Puppy"], ["?x a :Dog"]),
    ("cls-int2", ["?x a :Puppy"], ["?x a :Young"]),
    ("cls-uni", ["?x a :Dog"], ["?x a :Pet"]),
    ("cls-uni", ["?x a :Cat"], ["?x a :Pet"]),
]


def _shape(rule):
    """A rule as (name, body, head) of text triples, variables renamed in order of use."""
    names: dict = {}

    def text(x):
        if isinstance(x, Var):
            return names.setdefault(x, f"?v{len(names)}")
        return "a" if x == RDF.type else str(x).replace(T, ":")

    return (rule.name, tuple(" ".join(map(text, (a.s, a.p, a.o))) for a in rule.body),
            tuple(" ".join(map(text, (a.s, a.p, a.o))) for a in rule.head))


def _atoms(texts):
    def term(w):
        return Var(w[1:]) if w[0] == "?" else RDF.type if w == "a" else URIRef(T + w[1:])
    return tuple(Atom(*map(term, a.split())) for a in texts)


def test_each_axiom_compiles_to_its_owl_rl_rule():
    expected = sorted(_shape(Rule(n, _atoms(body), _atoms(head))) for n, body, head in OWL_RL)
    assert sorted(_shape(r) for r in owl_rules(_facts(TBOX))) == expected
    # an annotation naming a property class, or a restriction without its property,
    # declares nothing
    more = _facts(TBOX, PREFIXES + """:note rdfs:seeAlso owl:SymmetricProperty ,
        owl:TransitiveProperty .  :Odd owl:hasValue :red ; owl:someValuesFrom :Animal ;
        owl:allValuesFrom :Cat .""")
    assert sorted(_shape(r) for r in owl_rules(more)) == expected


def test_the_compiled_rules_agree_with_the_sparql_oracle():
    engine, asserted = _closure_by_engine()
    expected = oracle.closure(asserted, [])
    # the oracle's templates leave out intersection membership and property chains
    beyond = {t("fido", "a", "Puppy"), t("ed", "uncleOf", "al")}
    assert engine.facts - beyond == expected
    assert beyond <= engine.facts


def test_one_rule_per_axiom_and_none_for_a_class_equal_to_itself():
    g = _facts(PREFIXES + """:A rdfs:subClassOf :B , :A .  :A owl:equivalentClass :A .
        :p rdfs:subPropertyOf :p .  :p owl:equivalentProperty :p .  :A rdfs:subClassOf :B .
        :p rdfs:domain owl:Thing ; rdfs:range rdfs:Resource .
        :C owl:intersectionOf () .  :q owl:propertyChainAxiom () .""")
    rules = owl_rules(g)
    assert [r.name for r in rules] == ["cax-sco"]
    assert rules[0].body == (Atom(Var("x"), RDF.type, g.namespace_manager.expand_curie(":A")),)


def test_no_rule_makes_a_class_of_a_datatype():
    g = _facts(PREFIXES + """:Code a rdfs:Datatype .
        :p rdfs:range rdfs:Literal .  :q rdfs:range xsd:int .  :r rdfs:range :Code .
        :Age rdfs:subClassOf xsd:integer .  :Name rdfs:subClassOf rdfs:Literal .
        :Pin rdfs:subClassOf :Code .  :Dog rdfs:subClassOf :Animal .""")
    a = g.namespace_manager.expand_curie
    assert [(r.name, r.head) for r in owl_rules(g)] == [
        ("cax-sco", (Atom(Var("x"), RDF.type, a(":Animal")),))]


def test_unsupported_axioms_are_named_in_the_log(caplog):
    caplog.set_level("INFO", logger="mrtm.kb.rules")
    owl_rules(_facts(PREFIXES + ":p a owl:FunctionalProperty .  :a owl:sameAs :b ."))
    (line,) = [r.getMessage() for r in caplog.records]
    assert line.startswith("not compiled for incremental reasoning (owlrl baseline only): ")
    assert "sameAs" in line and "FunctionalProperty" in line


# -- SWRL ------------------------------------------------------------------------------

def _rule(body, head="[ a swrl:ClassAtom ; swrl:classPredicate :B ; swrl:argument1 var:x ]",
          label='rdfs:label "r1" ;'):
    return _facts(PREFIXES + f"""var:x a swrl:Variable . var:y a swrl:Variable .
        [ a swrl:Imp ; {label} swrl:body ( {body} ) ; swrl:head ( {head} ) ] .""")


def test_every_swrl_atom_kind_is_read():
    g = _rule("""[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 var:x ]
                 [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate :p ;
                   swrl:argument1 var:x ; swrl:argument2 var:y ]
                 [ a swrl:DatavaluedPropertyAtom ; swrl:propertyPredicate :age ;
                   swrl:argument1 var:x ; swrl:argument2 <urn:swrl:z> ]
                 [ a swrl:SameIndividualAtom ; swrl:argument1 var:x ; swrl:argument2 var:y ]
                 [ a swrl:DifferentIndividualsAtom ; swrl:argument1 var:x ;
                   swrl:argument2 :bob ]
                 [ a swrl:BuiltinAtom ; swrl:builtin swrlb:lessThan ;
                   swrl:arguments ( <urn:swrl:z> 30 ) ]""")
    (rule,) = swrl_rules(g)
    x, y, z = Var("x"), Var("y"), Var("z")          # urn:swrl names are variables too
    a = g.namespace_manager.expand_curie
    assert rule.name == "r1"
    assert rule.body == (Atom(x, RDF.type, a(":A")), Atom(x, a(":p"), y),
                         Atom(x, a(":age"), z))
    assert [(f.op, f.args[:1]) for f in rule.filters] == [
        ("equal", (x,)), ("notEqual", (x,)), ("lessThan", (z,))]
    assert rule.filters[1].args[1] == a(":bob") and str(rule.filters[2].args[1]) == "30"
    assert rule.head == (Atom(x, RDF.type, a(":B")),)


def test_rules_are_read_in_a_stable_order_and_unlabelled_ones_named():
    g = _facts(PREFIXES + """var:x a swrl:Variable .
        :named a swrl:Imp ; swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate :A ;
            swrl:argument1 var:x ] ) ; swrl:head ( [ a swrl:ClassAtom ;
            swrl:classPredicate :B ; swrl:argument1 var:x ] ) .
        [ a swrl:Imp ; rdfs:label "b-rule" ; swrl:body ( [ a swrl:ClassAtom ;
            swrl:classPredicate :B ; swrl:argument1 var:x ] ) ; swrl:head ( [ a swrl:ClassAtom ;
            swrl:classPredicate :C ; swrl:argument1 var:x ] ) ] .
        [ a swrl:Imp ; swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate :C ;
            swrl:argument1 var:x ] ) ; swrl:head ( [ a swrl:ClassAtom ;
            swrl:classPredicate :D ; swrl:argument1 var:x ] ) ] .""")
    # by label, then by node (a named rule's IRI sorts before rdflib's blank node ids);
    # an unlabelled blank rule is named by its place
    names = [r.name for r in swrl_rules(g)]
    assert names == [T + "named", "swrl-rule-1", "b-rule"]


@pytest.mark.parametrize("body, head, message", [
    ("[ a swrl:ClassAtom ; swrl:argument1 var:x ]", None,
     r"rule r1: atom \S+ has no swrl:classPredicate"),
    ("[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 [ ] ]", None,
     r"rule r1: blank node \S+ used as an argument"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin swrlb:pow ; swrl:arguments ( var:x 1 2 ) ]", None,
     r"rule r1: built-in http://www.w3.org/2003/11/swrlb#pow is not supported \(supported: "
     r"swrlb:equal, swrlb:notEqual, swrlb:lessThan, swrlb:lessThanOrEqual, "
     r"swrlb:greaterThan, swrlb:greaterThanOrEqual, swrlb:add, swrlb:multiply, "
     r"swrlb:subtract, swrlb:divide\)"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin swrlb:add ; swrl:arguments ( var:x 1 ) ]", None,
     r"rule r1: swrlb:add needs at least 3 arguments, got 2"),
    ("[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 var:x ] "
     "[ a swrl:BuiltinAtom ; swrl:builtin swrlb:divide ; swrl:arguments ( var:y var:x 1 2 ) ]",
     None, r"rule r1: swrlb:divide needs 3 arguments, got 4"),
    ("[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 var:x ] "
     "[ a swrl:BuiltinAtom ; swrl:builtin swrlb:add ; swrl:arguments ( var:x var:y 1 ) ]",
     None, r"rule r1: variable\(s\) \['y'\] of .* not bound by the body"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin :lessThan ; swrl:arguments ( var:x 1 ) ]", None,
     r"built-in http://example.org/t#lessThan is not supported"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin <urn:lessThan> ; swrl:arguments ( var:x 1 ) ]",
     None, r"built-in urn:lessThan is not supported"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin swrlb:lessThan ; swrl:arguments ( var:x ) ]", None,
     r"rule r1: swrlb:lessThan needs 2 arguments, got 1"),
    ("[ a swrl:DataRangeAtom ; swrl:argument1 var:x ]", None,
     r"rule r1: atom \S+ of type \['http://www.w3.org/2003/11/swrl#DataRangeAtom'\] is not "
     r"supported"),
    ("[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 var:x ]",
     "[ a swrl:BuiltinAtom ; swrl:builtin swrlb:equal ; swrl:arguments ( var:x var:x ) ]",
     r"rule r1: built-ins are not allowed in the head"),
    ("[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 var:x ]",
     "[ a swrl:ClassAtom ; swrl:classPredicate :B ; swrl:argument1 var:y ]",
     r"rule r1: variable\(s\) \['y'\] of .* not bound by the body"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin swrlb:equal ; swrl:arguments ( var:x 1 ) ]", None,
     r"rule r1: variable\(s\) \['x'\] of .* not bound by the body"),
])
def test_a_bad_swrl_rule_is_named(body, head, message):
    g = _rule(body) if head is None else _rule(body, head)
    with pytest.raises(RuleError, match=message):
        swrl_rules(g)


def test_a_rule_without_body_is_refused():
    with pytest.raises(RuleError, match="rule r0: empty body"):
        Rule("r0", (), (Atom(RDF.type, RDF.type, RDF.type),)).check()
    g = _facts(PREFIXES + """[ a swrl:Imp ; rdfs:label "r2" ; swrl:body () ;
        swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate :B ; swrl:argument1 :a ] ) ] .""")
    with pytest.raises(RuleError, match="rule r2: empty body"):
        swrl_rules(g)
    g = _facts(PREFIXES + """[ a swrl:Imp ; rdfs:label "r3" ;
        swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate :B ; swrl:argument1 :a ] ) ] .""")
    with pytest.raises(RuleError, match="rule r3: empty body"):       # none at all
        swrl_rules(g)


def test_builtin_and_atom_variables():
    x, y = Var("x"), Var("y")
    assert Builtin("equal", (x, 3)).vars() == {x}
    assert Atom(x, RDF.type, y).vars() == {x, y} and Atom(RDF.nil, RDF.type, 3).vars() == set()
    assert repr(x) == "?x"


CLASS_B = "[ a swrl:ClassAtom ; swrl:classPredicate :B ; swrl:argument1 var:x ]"


@pytest.mark.parametrize("atom, message", [
    ("[ a swrl:ClassAtom ; swrl:classPredicate :A ]", "has no swrl:argument1"),
    ("[ a swrl:IndividualPropertyAtom ; swrl:argument1 var:x ; swrl:argument2 var:y ]",
     "has no swrl:propertyPredicate"),
    ("[ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate :p ; swrl:argument2 var:y ]",
     "has no swrl:argument1"),
    ("[ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate :p ; swrl:argument1 var:x ]",
     "has no swrl:argument2"),
    ("[ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate :p ; swrl:argument1 [ ] ; "
     "swrl:argument2 var:y ]", "blank node"),
    ("[ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate :p ; swrl:argument1 var:x ; "
     "swrl:argument2 [ ] ]", "blank node"),
    ("[ a swrl:SameIndividualAtom ; swrl:argument2 var:x ]", "has no swrl:argument1"),
    ("[ a swrl:SameIndividualAtom ; swrl:argument1 var:x ]", "has no swrl:argument2"),
    ("[ a swrl:DifferentIndividualsAtom ; swrl:argument1 [ ] ; swrl:argument2 var:x ]",
     "blank node"),
    ("[ a swrl:DifferentIndividualsAtom ; swrl:argument1 var:x ; swrl:argument2 [ ] ]",
     "blank node"),
    ("[ a swrl:BuiltinAtom ; swrl:arguments ( var:x 1 ) ]", "has no swrl:builtin"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin swrlb:equal ]", "has no swrl:arguments"),
    ("[ a swrl:BuiltinAtom ; swrl:builtin swrlb:equal ; swrl:arguments ( var:x [ ] ) ]",
     "blank node"),
])
def test_every_faulty_atom_is_named_with_its_rule(atom, message):
    g = _rule(f"[ a swrl:ClassAtom ; swrl:classPredicate :A ; swrl:argument1 var:x ] {atom}",
              label='rdfs:label "faulty" ;')
    with pytest.raises(RuleError, match=f"^rule faulty: .*{message}"):
        swrl_rules(g)


def test_variables_are_named_by_the_last_part_of_their_iri():
    g = _facts(PREFIXES + """<http://example.org/vars/who> a swrl:Variable .
        <urn:swrl:var#what> a swrl:Variable .
        [ a swrl:Imp ; rdfs:label "r" ;
          swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate :A ;
                        swrl:argument1 <http://example.org/vars/who> ] ) ;
          swrl:head ( [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate :p ;
                        swrl:argument1 <http://example.org/vars/who> ;
                        swrl:argument2 <urn:swrl:var#what> ] ) ] .""")
    with pytest.raises(RuleError, match=r"variable\(s\) \['what'\]"):
        swrl_rules(g)
    g = _facts(PREFIXES + """<http://example.org/vars/who> a swrl:Variable .
        [ a swrl:Imp ; rdfs:label "r" ;
          swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate :A ;
                        swrl:argument1 <http://example.org/vars/who> ]
                      [ a swrl:DatavaluedPropertyAtom ; swrl:propertyPredicate :age ;
                        swrl:argument1 <http://example.org/vars/who> ;
                        swrl:argument2 <urn:swrl:ns:years> ] ) ;
          swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate :B ;
                        swrl:argument1 <http://example.org/vars/who> ] ) ] .""")
    (rule,) = swrl_rules(g)
    assert [(a.s, a.o) for a in rule.body][1] == (Var("who"), Var("years"))
    assert rule.head[0].s == Var("who")


def test_rules_are_ordered_by_label_then_iri_and_only_imps_are_rules():
    def imp(iri, label, cls):
        lab = f'rdfs:label "{label}" ;' if label else ""
        return f"""{iri} a swrl:Imp ; {lab}
            swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate :{cls} ;
                          swrl:argument1 var:x ] ) ; swrl:head ( {CLASS_B} ) ."""
    g = _facts(PREFIXES + "var:x a swrl:Variable . :note rdfs:seeAlso swrl:Imp ."
               + imp(":z", "A-rule", "A") + imp(":m", "m-rule", "C") + imp(":a", "", "D"))
    assert [r.name for r in swrl_rules(g)] == [T + "a", "A-rule", "m-rule"]
    # one label, five rules: by IRI, whatever order the graph holds them in
    g = _facts(PREFIXES + "var:x a swrl:Variable ." + "".join(
        imp(f":{n}", "same", f"From{n}") for n in "ecadb"))
    rules = swrl_rules(g)
    assert [r.name for r in rules] == ["same"] * 5
    assert [str(r.body[0].o) for r in rules] == [T + "From" + n for n in "abcde"]
