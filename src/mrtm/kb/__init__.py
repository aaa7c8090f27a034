"""Knowledge base: the Guided Tour ontology, incremental inference, deltas (paper §5.2-5.3).

Pure Python over rdflib (no ROS, no LCM). ``KnowledgeBase`` holds one robot's graph kept
closed under the ontology's OWL RL axioms and SWRL rules, builds the semantic concepts,
and exports / imports deltas for peers.
"""
from mrtm.kb.errors import DeltaError, KbError, KbSyntaxError, QueryError, RuleError
from mrtm.kb.kb import PROFILE_FIELDS, KnowledgeBase
from mrtm.kb.vocab import DATA, EXAMPLE_FILE, GT, ONTOLOGY_FILE

__all__ = ["KnowledgeBase", "KbError", "KbSyntaxError", "DeltaError", "RuleError",
           "QueryError", "GT", "DATA", "ONTOLOGY_FILE", "EXAMPLE_FILE", "PROFILE_FIELDS"]
