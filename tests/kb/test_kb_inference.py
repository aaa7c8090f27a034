"""Inference on the paper's example; rules read from the file; incremental retraction."""
from __future__ import annotations

import shutil

from decimal import Decimal

import pytest
from rdflib import Graph, Literal

from mrtm.kb import EXAMPLE_FILE, GT, ONTOLOGY_FILE, KnowledgeBase, RuleError
from mrtm.kb import oracle
from swrl_sparql import PAPER_RULES, updates
from mrtm.kb.tbox import full_owlrl_closure
from mrtm.kb.vocab import DATA, RDF
from mrtm.semantic import GuidedTour

TOUR, COBOT, ANNA, CARLOS, LAB = (DATA.Robotics_tour, DATA.Cobot_1, DATA.Anna, DATA.Carlos,
                                 DATA.Robotics_lab)


def test_paper_example_infers_guide_participants_and_knowledge(example_kb):
    facts, asserted = example_kb.engine.facts, example_kb.engine.asserted
    assert (TOUR, GT.hasTourGuide, COBOT) in facts          # owl:inverseOf hasActivity
    assert (TOUR, GT.hasTourGuide, COBOT) not in asserted
    for user in (ANNA, CARLOS):
        assert (TOUR, GT.hasTourParticipant, user) in facts    # rule 1
        assert (user, GT.hasKnowledge, LAB) in facts           # rule 2
        assert (user, GT.hasKnowledge, LAB) not in asserted
    assert (COBOT, RDF.type, GT.MobileRobot) in facts          # Companion subClassOf
    assert example_kb.knowledge("Carlos") == {"Robotics_lab"}
    rows = example_kb.query("SELECT ?u WHERE { ?u gt:hasKnowledge :Robotics_lab } ORDER BY ?u")
    assert [r[0] for r in rows] == [ANNA, CARLOS]


def test_graph_and_engine_hold_the_same_facts_as_the_sparql_oracle(example_kb):
    expected = oracle.closure(example_kb.engine.asserted, PAPER_RULES)
    assert example_kb.engine.facts == expected
    assert set(example_kb.graph) == expected
    ontology = Graph().parse(ONTOLOGY_FILE)
    assert oracle.closure(example_kb.engine.asserted, updates(ontology)) == expected


def test_knowledge_agrees_with_a_full_owlrl_closure(example_kb):
    g = Graph()
    g.parse(ONTOLOGY_FILE)
    g.parse(EXAMPLE_FILE)
    rules = PAPER_RULES
    for _ in range(3):                       # owlrl has no SWRL: alternate it with the rules
        full_owlrl_closure(g)
        for r in rules:
            g.update(r)
    for p in (GT.hasKnowledge, GT.hasTourParticipant, GT.hasTourGuide):
        assert set(g.subject_objects(p)) == set(
            (s, o) for s, pp, o in example_kb.engine.facts if pp == p)


RULE = """
@prefix gt: <http://example.org/mrtm/guided_tour#> .
@prefix swrl: <http://www.w3.org/2003/11/swrl#> .
@prefix swrlb: <http://www.w3.org/2003/11/swrlb#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix var: <urn:swrl:var#> .
gt:AdultVisitor a owl:Class ; rdfs:subClassOf gt:User .
gt:hasGiven a owl:ObjectProperty .
var:r a swrl:Variable . var:t a swrl:Variable . var:c a swrl:Variable .
var:u a swrl:Variable . var:a a swrl:Variable .
[ a swrl:Imp ; rdfs:label "guideGaveContent" ;
  swrl:body ( [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate gt:hasTourGuide ;
                swrl:argument1 var:t ; swrl:argument2 var:r ]
              [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate gt:hasContent ;
                swrl:argument1 var:t ; swrl:argument2 var:c ] ) ;
  swrl:head ( [ a swrl:IndividualPropertyAtom ; swrl:propertyPredicate gt:hasGiven ;
                swrl:argument1 var:r ; swrl:argument2 var:c ] ) ] .
[ a swrl:Imp ; rdfs:label "adult" ;
  swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate gt:User ; swrl:argument1 var:u ]
              [ a swrl:DatavaluedPropertyAtom ; swrl:propertyPredicate gt:age ;
                swrl:argument1 var:u ; swrl:argument2 var:a ]
              [ a swrl:BuiltinAtom ; swrl:builtin swrlb:greaterThan ;
                swrl:arguments ( var:a 30 ) ] ) ;
  swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate gt:AdultVisitor ;
                swrl:argument1 var:u ] ) ] .
"""


def test_a_rule_added_to_the_ontology_works_without_code_change(tmp_path):
    copy = tmp_path / "guided_tour_plus.ttl"
    shutil.copy(ONTOLOGY_FILE, copy)
    with open(copy, "a") as fh:
        fh.write(RULE)
    kb = KnowledgeBase(copy)
    kb.load(EXAMPLE_FILE)
    assert len(kb.compiled.swrl) == 4
    assert (COBOT, GT.hasGiven, LAB) in kb.engine.facts
    assert (ANNA, RDF.type, GT.AdultVisitor) in kb.engine.facts        # 34 > 30
    assert (CARLOS, RDF.type, GT.AdultVisitor) not in kb.engine.facts  # 27
    kb.add([(CARLOS, GT.age, Literal(31))])
    assert (CARLOS, RDF.type, GT.AdultVisitor) in kb.engine.facts
    assert kb.engine.facts == oracle.closure(kb.engine.asserted, updates(Graph().parse(copy)))


def test_a_rule_with_an_unbound_head_variable_is_refused(tmp_path):
    bad = RULE.replace("swrl:argument1 var:r ; swrl:argument2 var:c ] ) ] .",
                       "swrl:argument1 var:zz ; swrl:argument2 var:c ] ) ] .")
    copy = tmp_path / "bad_rule.ttl"
    copy.write_text(ONTOLOGY_FILE.read_text() + bad)
    with pytest.raises(RuleError, match="guideGaveContent.*zz"):
        KnowledgeBase(copy)


def test_new_tour_and_participant_changes_update_only_what_they_reach(example_kb):
    kb = example_kb
    kb.add_participant("Cobot_1", "Dana")
    assert (TOUR, GT.hasTourParticipant, DATA.Dana) in kb.engine.facts   # rule 1, as written
    assert kb.knowledge("Dana") == {"Robotics_lab"}
    new = kb.record_tour(GuidedTour("T2", "Robotics_projects", "Cobot_1", ("Anna",),
                                    "2011-12-18T07:40:00"))
    assert (DATA.T2, GT.hasTourGuide, COBOT) in new
    assert kb.knowledge("Anna") == {"Robotics_lab", "Robotics_projects"}
    assert kb.knowledge("Carlos") == {"Robotics_lab", "Robotics_projects"}   # in the group
    gone = kb.remove_participant("Cobot_1", "Carlos")
    assert (CARLOS, GT.hasKnowledge, LAB) in gone
    assert kb.knowledge("Carlos") == frozenset()
    assert kb.knowledge("Anna") == {"Robotics_lab", "Robotics_projects"}   # stated on T2
    assert (CARLOS, GT.hasKnowledge, LAB) not in set(kb.graph)
    assert kb.engine.facts == oracle.closure(kb.engine.asserted, PAPER_RULES)


#: one class per comparison built-in, each against the age 30 (the paper's rule 2 style)
BOUNDARY_RULES = {"greaterThan": "Over30", "greaterThanOrEqual": "AtLeast30",
                  "lessThan": "Under30", "lessThanOrEqual": "AtMost30", "equal": "Exactly30",
                  "notEqual": "Not30"}


def _boundary_ontology(tmp_path):
    text = ["@prefix gt: <http://example.org/mrtm/guided_tour#> .",
            "@prefix swrl: <http://www.w3.org/2003/11/swrl#> .",
            "@prefix swrlb: <http://www.w3.org/2003/11/swrlb#> .",
            "@prefix owl: <http://www.w3.org/2002/07/owl#> .",
            "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .",
            "@prefix var: <urn:swrl:var#> .",
            "var:u a swrl:Variable . var:a a swrl:Variable ."]
    for op, cls in BOUNDARY_RULES.items():
        text.append(f"""gt:{cls} a owl:Class ; rdfs:subClassOf gt:User .
[ a swrl:Imp ; rdfs:label "{cls}" ;
  swrl:body ( [ a swrl:ClassAtom ; swrl:classPredicate gt:User ; swrl:argument1 var:u ]
              [ a swrl:DatavaluedPropertyAtom ; swrl:propertyPredicate gt:age ;
                swrl:argument1 var:u ; swrl:argument2 var:a ]
              [ a swrl:BuiltinAtom ; swrl:builtin swrlb:{op} ; swrl:arguments ( var:a 30 ) ] ) ;
  swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate gt:{cls} ; swrl:argument1 var:u ] ) ] .""")
    path = tmp_path / "boundaries.ttl"
    path.write_text(ONTOLOGY_FILE.read_text() + "\n".join(text) + "\n")
    return path


def test_comparison_built_ins_at_the_threshold(tmp_path):
    path = _boundary_ontology(tmp_path)
    kb = KnowledgeBase(path)
    people = {"Ann": 29, "Ben": 30, "Cy": 31, "Di": 30.0, "Ed": 29.5}
    for name, age in people.items():
        kb.add([(DATA[name], RDF.type, GT.User), (DATA[name], GT.age, Literal(age))])
    expected = {"Over30": {"Cy"}, "AtLeast30": {"Ben", "Cy", "Di"}, "Under30": {"Ann", "Ed"},
                "AtMost30": {"Ann", "Ben", "Di", "Ed"}, "Exactly30": {"Ben", "Di"},
                "Not30": {"Ann", "Cy", "Ed"}}
    for cls, members in expected.items():
        got = {str(s).rsplit("#", 1)[-1] for s, p, o in kb.engine.facts
               if p == RDF.type and o == GT[cls]}
        assert got == members, cls
    # the oracle reads the same rules without the engine's compiler, and agrees
    assert kb.engine.facts == oracle.closure(kb.engine.asserted, updates(Graph().parse(path)))
    # an age moving across the threshold moves the classes, both ways
    kb.remove([(DATA.Ben, GT.age, Literal(30))])
    kb.add([(DATA.Ben, GT.age, Literal(31))])
    assert (DATA.Ben, RDF.type, GT.Over30) in kb.engine.facts
    assert (DATA.Ben, RDF.type, GT.Exactly30) not in kb.engine.facts


def test_an_order_with_a_value_of_another_kind_is_false_and_it_is_not_equal(tmp_path):
    kb = KnowledgeBase(_boundary_ontology(tmp_path))
    kb.add([(DATA.Zed, RDF.type, GT.User), (DATA.Zed, GT.age, Literal("thirty"))])
    classes = {o for s, p, o in kb.engine.facts if s == DATA.Zed and p == RDF.type}
    assert classes & {GT[c] for c in BOUNDARY_RULES.values()} == {GT.Not30}   # SWRL: not the same


#: the math built-ins of SWRL (the paper names them): each derives a value from a visitor's
#: age, and one checks a bound result (multiply as a test: ages whose double is 60)
MATH_RULES = {
    "nextAge": ("add", "( var:n var:a 1 )"), "yearsTo65": ("subtract", "( var:n 65 var:a )"),
    "ageInMonths": ("multiply", "( var:n var:a 12 )"), "halfAge": ("divide", "( var:n var:a 2 )"),
    "ageInDecades": ("divide", "( var:n var:a 10.0e0 )")}


def _by_value(facts):
    """Facts with each numeric literal as its value."""
    def v(term):
        value = term.toPython() if isinstance(term, Literal) else term
        return float(value) if isinstance(value, (int, float, Decimal)) and \
            not isinstance(value, bool) else term
    return {(s, p, v(o)) for s, p, o in facts}


def _math_ontology(tmp_path):
    text = ["@prefix gt: <http://example.org/mrtm/guided_tour#> .",
            "@prefix swrl: <http://www.w3.org/2003/11/swrl#> .",
            "@prefix swrlb: <http://www.w3.org/2003/11/swrlb#> .",
            "@prefix owl: <http://www.w3.org/2002/07/owl#> .",
            "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .",
            "@prefix var: <urn:swrl:var#> .",
            "var:u a swrl:Variable . var:a a swrl:Variable . var:n a swrl:Variable .",
            "gt:Thirty a owl:Class ; rdfs:subClassOf gt:User ."]
    body = """[ a swrl:ClassAtom ; swrl:classPredicate gt:User ; swrl:argument1 var:u ]
              [ a swrl:DatavaluedPropertyAtom ; swrl:propertyPredicate gt:age ;
                swrl:argument1 var:u ; swrl:argument2 var:a ]"""
    for prop, (op, args) in MATH_RULES.items():
        text.append(f"""gt:{prop} a owl:DatatypeProperty .
[ a swrl:Imp ; rdfs:label "{prop}" ;
  swrl:body ( {body} [ a swrl:BuiltinAtom ; swrl:builtin swrlb:{op} ; swrl:arguments {args} ] ) ;
  swrl:head ( [ a swrl:DatavaluedPropertyAtom ; swrl:propertyPredicate gt:{prop} ;
                swrl:argument1 var:u ; swrl:argument2 var:n ] ) ] .""")
    text.append(f"""[ a swrl:Imp ; rdfs:label "Thirty" ;
  swrl:body ( {body} [ a swrl:BuiltinAtom ; swrl:builtin swrlb:multiply ;
                       swrl:arguments ( 60 var:a 2 ) ] ) ;
  swrl:head ( [ a swrl:ClassAtom ; swrl:classPredicate gt:Thirty ; swrl:argument1 var:u ] ) ] .""")
    path = tmp_path / "math.ttl"
    path.write_text(ONTOLOGY_FILE.read_text() + "\n".join(text) + "\n")
    return path


def test_math_built_ins_derive_values_as_the_sparql_oracle_does(tmp_path):
    path = _math_ontology(tmp_path)
    kb = KnowledgeBase(path)
    for name, age in {"Ann": 30, "Ben": 9, "Cy": 30.5, "Di": "thirty"}.items():
        kb.add([(DATA[name], RDF.type, GT.User), (DATA[name], GT.age, Literal(age))])

    def value(who, prop):
        (got,) = [o for s, p, o in kb.engine.facts if s == DATA[who] and p == GT[prop]]
        return got.toPython()
    assert (value("Ann", "nextAge"), value("Ann", "yearsTo65"), value("Ann", "ageInMonths")) \
        == (31, 35, 360)
    assert str(value("Ben", "halfAge")) == "4.5"                  # integers divide to a decimal
    assert value("Cy", "ageInDecades") == 3.05 and value("Cy", "nextAge") == 31.5
    assert not [f for f in kb.engine.facts if f[0] == DATA.Di and f[1] == GT.nextAge]
    thirty = {str(s).rsplit("#", 1)[-1] for s, p, o in kb.engine.facts
              if p == RDF.type and o == GT.Thirty}
    assert thirty == {"Ann"}
    # the oracle reads the same rules without the engine's compiler, and agrees on every
    # value (rdflib's SPARQL types a product of integers, or a double over an integer, as
    # a decimal, where XPath, and the engine, keep an integer or a double)
    assert _by_value(kb.engine.facts) == _by_value(
        oracle.closure(kb.engine.asserted, updates(Graph().parse(path))))
    # a changed age changes what was derived from it
    kb.remove([(DATA.Ann, GT.age, Literal(30))])
    kb.add([(DATA.Ann, GT.age, Literal(40))])
    assert value("Ann", "nextAge") == 41 and (DATA.Ann, RDF.type, GT.Thirty) not in kb.engine.facts
