"""Evaluation of paper §6.2: generated test sets, simulated tours, Fig. 9, Fig. 10, Table 1.

Pure Python (no ROS, no LCM). ``generator`` makes seeded test sets (concepts and Turtle);
``simulation`` runs one tour in simulated time with the planner (``mrtm.planner``), the
matching (``mrtm.collab.matching``) and one KnowledgeBase per robot; ``experiment_names``
runs the five strategies over the sets; ``table1``, ``figures`` and ``beyond`` make the
outputs of ``mrtm-eval`` (``cli``).
"""
from mrtm.evaluation.generator import TOPICS, SetConfig, TestSet, generate_set, generate_sets
from mrtm.evaluation.simulation import experiment_names, SimConfig, TourResult, simulate

__all__ = ["experiment_names", "SetConfig", "SimConfig", "TOPICS", "TestSet", "TourResult",
           "generate_set", "generate_sets", "simulate"]
