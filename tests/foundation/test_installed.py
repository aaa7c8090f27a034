"""An installed package finds its ontology, configs and content without a source checkout:
``pip install .`` into a prefix (run from there), and the catkin install space's layout."""
import os
import subprocess
import sys
from pathlib import Path

from mrtm.paths import find_root

ROOT = Path(__file__).resolve().parents[2]


def test_pip_install_into_a_prefix_runs_mrtm_plan_and_mrtm_kb(tmp_path):
    prefix = tmp_path / "prefix"
    run = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                          "--no-build-isolation", "--disable-pip-version-check",
                          "--ignore-installed",          # never touch the venv's own install
                          "--prefix", prefix, str(ROOT)], capture_output=True, text=True,
                         timeout=180, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    site = next(prefix.glob("lib/python3*/site-packages"))
    share = prefix / "share" / "mrtm"
    env = dict(os.environ, PYTHONPATH=str(site))
    env.pop("MRTM_ROOT", None)
    where = subprocess.run([sys.executable, "-c", "import mrtm.paths as p; print(p.__file__); "
                            "print(p.ROOT)"], capture_output=True, text=True, env=env,
                           cwd=tmp_path, timeout=60)
    module, root = where.stdout.split()
    assert Path(module).is_relative_to(site) and Path(root) == share   # not the checkout
    plan = subprocess.run([prefix / "bin" / "mrtm-plan",
                           share / "config" / "scenarios" / "paper_example.yaml"],
                          capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert plan.returncode == 0 and '"selected": "people"' in plan.stdout, plan.stderr
    kb = subprocess.run([prefix / "bin" / "mrtm-kb", share / "ontologies" / "examples" /
                         "robotics_tour.ttl", "--query",
                         "PREFIX gt: <http://example.org/mrtm/guided_tour#> "
                         "SELECT ?p WHERE { ?p gt:hasKnowledge ?c }"],
                        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert kb.returncode == 0 and "data#Anna" in kb.stdout, kb.stderr
    assert (share / "launch_scripts").is_dir() and (share / "lcmtypes").is_dir()


def test_the_catkin_install_space_layout_is_found(tmp_path, monkeypatch):
    monkeypatch.delenv("MRTM_ROOT", raising=False)
    here = tmp_path / "install" / "lib" / "python3" / "dist-packages" / "mrtm" / "paths.py"
    here.parent.mkdir(parents=True)
    here.touch()
    (tmp_path / "install" / "share" / "mrtm" / "ontologies").mkdir(parents=True)
    assert find_root(here) == tmp_path / "install" / "share" / "mrtm"
    assert find_root(ROOT / "src" / "mrtm" / "paths.py") == ROOT          # a checkout
