"""The shipped ontology: OWL 2 Turtle with the issue's local names and the paper's rules."""
from __future__ import annotations

from rdflib import Graph

from mrtm.kb import GT, ONTOLOGY_FILE
from mrtm.kb.rules import Atom, Var, swrl_rules
from mrtm.kb.tbox import compile_ontology, fingerprint
from mrtm.kb.vocab import OWL, RDF, SWRL

CLASSES = ["Content", "Location", "Building", "Floor", "Office", "Elevator", "Subject",
           "LevelOfDetail", "GuidedTour", "MobileRobot", "Receptionist", "Companion", "User"]
OBJECT_PROPERTIES = ["hasDetails", "hasMetadata", "onLocation", "hasContent", "hasTourGuide",
                     "hasActivity", "hasTourParticipant", "hasParticipant", "hasInterest",
                     "hasKnowledge", "hasTourKnowledge"]
DATA_PROPERTIES = ["tourInformation", "timestamp", "name", "age", "picture", "placeOfOrigin",
                   "city", "language"]


def _graph() -> Graph:
    g = Graph()
    g.parse(ONTOLOGY_FILE, format="turtle")
    return g


def test_declares_the_local_names_of_the_issue():
    g = _graph()
    assert (None, RDF.type, OWL.Ontology) in g
    for name in CLASSES:
        assert (GT[name], RDF.type, OWL.Class) in g, name
    for name in OBJECT_PROPERTIES:
        assert (GT[name], RDF.type, OWL.ObjectProperty) in g, name
    for name in DATA_PROPERTIES:
        assert (GT[name], RDF.type, OWL.DatatypeProperty) in g, name
    assert (GT.hasTourGuide, OWL.inverseOf, GT.hasActivity) in g
    for name in ("introduction", "details"):
        assert (GT[name], RDF.type, GT.LevelOfDetail) in g
    for name in ("architecture", "history", "research", "people"):
        assert (GT[name], RDF.type, GT.Subject) in g


def test_the_two_swrl_rules_are_the_papers():
    g = _graph()
    assert len(set(g.subjects(RDF.type, SWRL.Imp))) == 2
    rules = {r.name: r for r in swrl_rules(g)}
    robot, tour, user, content = Var("robot"), Var("tour"), Var("user"), Var("content")
    r1, r2 = rules["tourParticipant"], rules["participantKnowledge"]
    assert set(r1.body) == {Atom(robot, RDF.type, GT.MobileRobot), Atom(tour, RDF.type, GT.GuidedTour),
                            Atom(user, RDF.type, GT.User), Atom(robot, GT.hasActivity, tour),
                            Atom(robot, GT.hasParticipant, user)}
    assert r1.head == (Atom(tour, GT.hasTourParticipant, user),)
    assert set(r2.body) == {Atom(tour, RDF.type, GT.GuidedTour), Atom(user, RDF.type, GT.User),
                            Atom(content, RDF.type, GT.Content),
                            Atom(tour, GT.hasTourParticipant, user),
                            Atom(tour, GT.hasContent, content)}
    assert r2.head == (Atom(user, GT.hasKnowledge, content),)


def test_compiled_once_then_read_from_the_cache_keyed_by_the_file(tmp_path, kb_cache):
    copy = tmp_path / "gt.ttl"
    copy.write_text(ONTOLOGY_FILE.read_text() + f"\n# {tmp_path.name}\n")   # bytes unseen
    first = compile_ontology([copy])
    again = compile_ontology([copy])
    assert not first.from_cache and again.from_cache
    assert set(again.closure) == set(first.closure)
    assert any(kb_cache.glob(f"ontology-{first.fingerprint[:32]}*"))
    old = fingerprint([copy])
    copy.write_text(copy.read_text() + "\n<urn:x> a <urn:y> .\n")
    assert fingerprint([copy]) != old
    assert not compile_ontology([copy]).from_cache
