"""Namespaces and file locations of the Guided Tour ontology."""
from __future__ import annotations

from rdflib import Namespace, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD

from mrtm.paths import ontology_path

__all__ = ["GT", "DATA", "SWRL", "SWRLB", "ONTOLOGY_FILE", "EXAMPLE_FILE", "SCHEMA_NAMESPACES",
           "is_schema", "OWL", "RDF", "RDFS", "XSD"]

GT = Namespace("http://example.org/mrtm/guided_tour#")
"""The ontology's classes, properties, subjects and levels of detail."""
DATA = Namespace("http://example.org/mrtm/data#")
"""Default namespace of individuals (locations, content, robots, users, tours)."""
SWRL = Namespace("http://www.w3.org/2003/11/swrl#")
SWRLB = Namespace("http://www.w3.org/2003/11/swrlb#")

ONTOLOGY_FILE = ontology_path("guided_tour.ttl")
EXAMPLE_FILE = ontology_path("examples/robotics_tour.ttl")

SCHEMA_NAMESPACES = (str(RDF), str(RDFS), str(OWL), str(XSD), str(SWRL), str(SWRLB))


# Terms the hot paths use, made once: ``GT.name`` makes a new URIRef at every access.
TYPE = RDF.type
GUIDED_TOUR, USER = GT.GuidedTour, GT.User
HAS_CONTENT, HAS_TOUR_GUIDE, TIMESTAMP = GT.hasContent, GT.hasTourGuide, GT.timestamp
HAS_TOUR_PARTICIPANT, HAS_PARTICIPANT = GT.hasTourParticipant, GT.hasParticipant
HAS_TOUR_KNOWLEDGE, HAS_PROFILE_KNOWLEDGE = GT.hasTourKnowledge, GT.hasProfileKnowledge


def is_schema(term) -> bool:
    """True for a term of the RDF, RDFS, OWL, XSD or SWRL vocabularies."""
    return isinstance(term, URIRef) and str(term).startswith(SCHEMA_NAMESPACES)
