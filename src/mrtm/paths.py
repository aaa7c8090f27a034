"""Where the package's shipped files are: config/, ontologies/, lcmtypes/."""
from __future__ import annotations

import os
from pathlib import Path

#: The package root (the folder holding package.xml); MRTM_ROOT overrides it.
ROOT = Path(os.environ.get("MRTM_ROOT") or Path(__file__).resolve().parents[2])


def config_path(name: str) -> Path:
    return ROOT / "config" / name


def ontology_path(name: str) -> Path:
    return ROOT / "ontologies" / name
