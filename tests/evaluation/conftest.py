"""Fixtures of the evaluation tests: a private ontology cache and a small test set."""
from __future__ import annotations

import pytest

from mrtm.evaluation import SetConfig, generate_set

SMALL = SetConfig(floors=3, offices_per_floor=8)


@pytest.fixture(scope="session", autouse=True)
def kb_cache(tmp_path_factory):
    """Ontologies compile into one private cache folder for the whole session."""
    folder = tmp_path_factory.mktemp("mrtm-cache")
    mp = pytest.MonkeyPatch()
    mp.setenv("MRTM_CACHE_DIR", str(folder))
    yield folder
    mp.undo()


@pytest.fixture(scope="session")
def small_set():
    """A three-storey set of the default robots and groups, seed 3."""
    return generate_set(SMALL, seed=3)
