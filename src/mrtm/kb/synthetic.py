"""The Guided Tour ontology padded to Table 1's sizes, and the counts Table 1 reports.

``synthetic_ontology`` extends the Guided Tour ontology with generated classes (subclass
trees under its classes), object properties (domains, ranges, some inverses and
subproperties) and data properties up to 316 / 212 / 47. The buildings reasoned over come
from the evaluation's generator (``mrtm.evaluation.table1.TABLE1_SET``).
"""
from __future__ import annotations

import logging
import random
from pathlib import Path

from rdflib import Graph, Literal, URIRef

from mrtm.kb.vocab import GT, ONTOLOGY_FILE, OWL, RDF, RDFS, XSD, is_schema

log = logging.getLogger(__name__)

__all__ = ["CLASSES", "OBJECT_PROPERTIES", "DATA_PROPERTIES", "synthetic_ontology", "counts"]

CLASSES, OBJECT_PROPERTIES, DATA_PROPERTIES = 316, 212, 47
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
