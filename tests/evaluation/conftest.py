"""Fixtures of the evaluation tests: a private ontology cache and a small test set."""
from __future__ import annotations

import pytest

from mrtm.evaluation import SetConfig, generate_set

SMALL = SetConfig(floors=3, offices_per_floor=8)


@pytest.fixture(scope="session", autouse=True)
def kb_cache(private_kb_cache):
    """Every test of this folder compiles ontologies into the session's private cache."""
    return private_kb_cache


@pytest.fixture(scope="session")
def small_set():
    """A three-storey set of the default robots and groups, seed 3."""
    return generate_set(SMALL, seed=3)
