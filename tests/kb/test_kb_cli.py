"""``mrtm-kb`` as a real subprocess."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from mrtm.kb import EXAMPLE_FILE

SCRIPT = Path(sys.executable).parent / "mrtm-kb"


def _run(kb_cache, *args):
    cmd = [str(SCRIPT)] if SCRIPT.exists() else [sys.executable, "-m", "mrtm.kb.cli"]
    env = {**os.environ, "MRTM_CACHE_DIR": str(kb_cache)}
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=60, env=env)


def test_what_does_carlos_know(kb_cache):
    out = _run(kb_cache, "--query", "SELECT ?c ?g WHERE { :Carlos gt:hasKnowledge ?c . "
               "?t gt:hasContent ?c ; gt:hasTourGuide ?g }", str(EXAMPLE_FILE))
    assert out.returncode == 0, out.stderr
    assert out.stdout == ("http://example.org/mrtm/data#Robotics_lab\t"
                          "http://example.org/mrtm/data#Cobot_1\n")


def test_literals_rows_and_unbound_values(kb_cache):
    out = _run(kb_cache, "--query", "SELECT ?n ?city WHERE { ?u a gt:User ; gt:name ?n . "
               "OPTIONAL { ?u gt:city ?city } } ORDER BY ?n", str(EXAMPLE_FILE))
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ["Anna\tMadrid", "Carlos\t"]


def test_malformed_file_is_an_error_naming_the_line(kb_cache, tmp_path):
    bad = tmp_path / "bad.ttl"
    bad.write_text("@prefix : <http://example.org/mrtm/data#> .\n\n:a :b .\n")
    out = _run(kb_cache, "--query", "SELECT * WHERE { ?s ?p ?o }", str(bad))
    assert out.returncode == 1 and out.stdout == ""
    assert "bad.ttl, line 3" in out.stderr
