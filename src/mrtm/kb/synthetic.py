"""Synthetic test material at Table 1's sizes: a padded ontology and a nine-storey building.

``synthetic_ontology`` extends the Guided Tour ontology with generated classes (subclass
trees under its classes), object properties (domains, ranges, some inverses and
subproperties) and data properties up to 316 / 212 / 47. ``building`` generates floors,
offices and elevators with coordinates, and content as the paper's generator does: each
office has content with probability 0.5, that content details with 0.5, and a second
topic with 0.5; plus robots and their participants.
"""
from __future__ import annotations

import logging
import random
from pathlib import Path

from rdflib import Graph, Literal, URIRef

from mrtm.kb.vocab import DATA, GT, ONTOLOGY_FILE, OWL, RDF, RDFS, XSD, is_schema

log = logging.getLogger(__name__)

__all__ = ["CLASSES", "OBJECT_PROPERTIES", "DATA_PROPERTIES", "synthetic_ontology", "building",
           "counts", "TOPICS"]

CLASSES, OBJECT_PROPERTIES, DATA_PROPERTIES = 316, 212, 47
TOPICS = ("architecture", "history", "research", "people")
SYN = "http://example.org/mrtm/synthetic#"


def _named(g: Graph, kind) -> list[URIRef]:
    return sorted(s for s in g.subjects(RDF.type, kind) if isinstance(s, URIRef))


def counts(g: Graph) -> dict:
    """Named classes, object and data properties, and typed individuals of a graph."""
    individuals = {s for s, o in g.subject_objects(RDF.type)
                   if isinstance(s, URIRef) and not is_schema(o) and not is_schema(s)}
    return {"classes": len(_named(g, OWL.Class)),
            "object_properties": len(_named(g, OWL.ObjectProperty)),
            "data_properties": len(_named(g, OWL.DatatypeProperty)),
            "individuals": len(individuals)}


def synthetic_ontology(path: str | Path, seed: int = 0) -> Path:
    """Write the Guided Tour ontology padded to Table 1's sizes to ``path``; return it."""
    rng = random.Random(seed)
    g = Graph()
    g.parse(ONTOLOGY_FILE, format="turtle")
    g.bind("gt", GT)
    g.bind("syn", SYN)
    roots = [GT.Content, GT.Location, GT.Office, GT.Subject, GT.User, GT.MobileRobot,
             GT.GuidedTour]
    classes = list(roots)
    have = counts(g)
    for i in range(CLASSES - have["classes"]):
        c = URIRef(f"{SYN}Class{i}")
        parent = rng.choice(classes if rng.random() < 0.6 else roots)
        g.add((c, RDF.type, OWL.Class))
        g.add((c, RDFS.subClassOf, parent))
        g.add((c, RDFS.label, Literal(f"Class {i}")))
        classes.append(c)
    props = []
    for i in range(OBJECT_PROPERTIES - have["object_properties"]):
        p = URIRef(f"{SYN}objectProperty{i}")
        g.add((p, RDF.type, OWL.ObjectProperty))
        g.add((p, RDFS.domain, rng.choice(classes)))
        g.add((p, RDFS.range, rng.choice(classes)))
        if props and rng.random() < 0.1:
            g.add((p, RDFS.subPropertyOf, rng.choice(props)))
        if i % 10 == 1:
            g.add((p, OWL.inverseOf, props[-1]))
        props.append(p)
    for i in range(DATA_PROPERTIES - have["data_properties"]):
        p = URIRef(f"{SYN}dataProperty{i}")
        g.add((p, RDF.type, OWL.DatatypeProperty))
        g.add((p, RDFS.domain, rng.choice(classes)))
        g.add((p, RDFS.range, XSD.string))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    g.serialize(path, format="turtle")
    return path


def _subclasses(g: Graph, root) -> list:
    return sorted(c for c in g.subjects(RDFS.subClassOf, root) if str(c).startswith(SYN))


def building(ontology: Graph | None = None, floors: int = 9, offices_per_floor: int = 70,
             robots: int = 2, participants_per_robot: int = 5, seed: int = 0) -> Graph:
    """A generated building with content, companion robots and their participants."""
    rng = random.Random(seed)
    office_types = _subclasses(ontology, GT.Office) if ontology is not None else []
    content_types = _subclasses(ontology, GT.Content) if ontology is not None else []
    g = Graph()
    b = DATA.Building
    g.add((b, RDF.type, GT.Building))
    g.add((b, RDFS.label, Literal("Generated building")))
    n_content = 0

    def content(office, topic, level, parent=None):
        nonlocal n_content
        c = DATA[f"Content{n_content}"]
        n_content += 1
        g.add((c, RDF.type, GT.Content))
        if content_types:
            g.add((c, RDF.type, rng.choice(content_types)))
        g.add((c, GT.hasMetadata, GT[topic]))
        g.add((c, GT.hasMetadata, GT[level]))
        g.add((c, GT.onLocation, office))
        g.add((c, GT.tourInformation, Literal(f"About {topic} at {office.split('#')[-1]}.")))
        if parent is not None:
            g.add((parent, GT.hasDetails, c))
        return c

    for f in range(1, floors + 1):
        floor = DATA[f"Floor-{f}"]
        g.add((floor, RDF.type, GT.Floor))
        g.add((floor, GT.floorNumber, Literal(f)))
        g.add((floor, GT.inBuilding, b))
        for e in range(2):
            el = DATA[f"Elevator-{f}{e}"]
            for t in ((el, RDF.type, GT.Elevator), (el, GT.onFloor, floor),
                      (el, GT.floorNumber, Literal(f)), (el, GT.x, Literal(10.0 + 60.0 * e)),
                      (el, GT.y, Literal(0.0))):
                g.add(t)
        for o in range(offices_per_floor):
            office = DATA[f"Office-{f}{o:03d}"]
            for t in ((office, RDF.type, GT.Office), (office, GT.onFloor, floor),
                      (office, GT.floorNumber, Literal(f)),
                      (office, GT.x, Literal(float(o % 35) * 2.0)),
                      (office, GT.y, Literal(float(o // 35) * 8.0)),
                      (office, RDFS.label, Literal(f"Office {f}{o:03d}"))):
                g.add(t)
            if office_types:
                g.add((office, RDF.type, rng.choice(office_types)))
            topics = rng.sample(TOPICS, 2)
            if rng.random() < 0.5:
                intro = content(office, topics[0], "introduction")
                if rng.random() < 0.5:
                    content(office, topics[0], "details", intro)
            if rng.random() < 0.5:
                content(office, topics[1], "introduction")
    for r in range(1, robots + 1):
        robot = DATA[f"cobot{r}"]
        g.add((robot, RDF.type, GT.Companion))
        g.add((robot, GT.name, Literal(f"CoBot {r}")))
        g.add((robot, GT.atLocation, DATA[f"Office-{r}000"]))
        for topic in rng.sample(TOPICS, 2):
            g.add((robot, GT.hasInterest, GT[topic]))
        for p in range(participants_per_robot):
            u = DATA[f"visitor{r}_{p}"]
            g.add((robot, GT.hasParticipant, u))
            g.add((u, RDF.type, GT.User))
            g.add((u, GT.name, Literal(f"Visitor {r}.{p}")))
            g.add((u, GT.age, Literal(rng.randint(8, 80))))
            g.add((u, GT.placeOfOrigin, Literal(rng.choice(["Spain", "Belgium", "USA"]))))
            for topic in rng.sample(TOPICS, 2):
                g.add((u, GT.hasInterest, GT[topic]))
    tank = DATA.tank
    g.add((tank, RDF.type, GT.Receptionist))
    g.add((tank, GT.name, Literal("Tank")))
    return g
