"""Semantic concepts: plain Python objects the planner and collaboration read (paper §5.1).

They hold no RDF; ``mrtm.kb`` builds them from the knowledge base, and ``mrtm-plan``
builds them from a scenario file.
"""
from mrtm.semantic.concepts import (Content, GuidedTour, Location, Participant, Robot,
                                    Topic, DETAILS, INTRODUCTION, LEVELS)

__all__ = ["Content", "GuidedTour", "Location", "Participant", "Robot", "Topic",
           "DETAILS", "INTRODUCTION", "LEVELS"]
