"""Fixtures of the knowledge-base tests: a private ontology cache and the paper's example."""
from __future__ import annotations

import pytest

from mrtm.kb import EXAMPLE_FILE, KnowledgeBase


@pytest.fixture(scope="session", autouse=True)
def kb_cache(private_kb_cache):
    """Every test of this folder compiles ontologies into the session's private cache."""
    return private_kb_cache


@pytest.fixture
def example_kb():
    """Cobot 1's knowledge base with the paper's example (section 5.2) loaded."""
    kb = KnowledgeBase(robot="Cobot_1")
    kb.load(EXAMPLE_FILE)
    return kb
