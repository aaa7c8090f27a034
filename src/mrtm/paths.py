"""Where the package's shipped files are: config/, ontologies/, lcmtypes/.

``ROOT`` is, in order: ``$MRTM_ROOT``; the source checkout this module is in (the folder
holding package.xml, for an editable install or the catkin devel space); else the
``share/mrtm`` folder of the prefix the package was installed into (``pip install .`` and
the catkin install space both put the package in ``PREFIX/lib/pythonX/...-packages/mrtm``
and these files in ``PREFIX/share/mrtm``).
"""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["ROOT", "config_path", "ontology_path", "find_root"]


def find_root(here: Path | None = None) -> Path:
    here = (here or Path(__file__)).resolve()
    if os.environ.get("MRTM_ROOT"):
        return Path(os.environ["MRTM_ROOT"])
    source = here.parents[2]                         # src/mrtm/paths.py in a checkout
    if (source / "package.xml").is_file() and (source / "ontologies").is_dir():
        return source
    share = here.parents[4] / "share" / "mrtm"       # PREFIX/lib/pythonX/site-packages/mrtm
    if (share / "ontologies").is_dir():
        return share
    return source


#: The folder holding config/, ontologies/ and lcmtypes/.
ROOT = find_root()


def config_path(name: str) -> Path:
    return ROOT / "config" / name


def ontology_path(name: str) -> Path:
    return ROOT / "ontologies" / name
