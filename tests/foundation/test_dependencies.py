"""Every third-party module imported under src/ is declared: pinned in requirements.txt when
it comes from PyPI (into .venv), or a Debian package that `make setup` installs (the
Makefile's APT_PACKAGES) and package.xml names, when it comes from Debian. A module that is
only here because this machine happens to carry it fails, naming where it was found."""
from __future__ import annotations

import ast
import importlib.metadata
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OURS = {"mrtm", "mrtm_lcm"}


def _imported() -> dict[str, set[str]]:
    """Top-level module -> the files under src/ that import it (anywhere in the file)."""
    found: dict[str, set[str]] = {}
    for path in (ROOT / "src").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top not in OURS:
                    found.setdefault(top, set()).add(str(path.relative_to(ROOT)))
    return found


def _pinned() -> set[str]:
    lines = (ROOT / "requirements.txt").read_text().splitlines()
    return {_norm(m.group(1)) for line in lines
            if (m := re.match(r"\s*([A-Za-z0-9_.-]+)==\S+", line))}


def _apt_packages() -> set[str]:
    text = (ROOT / "Makefile").read_text()
    block = re.search(r"^APT_PACKAGES :=(.*?)(?:\n\n|\n[A-Z_]+ )", text, re.S | re.M).group(1)
    return set(block.replace("\\\n", " ").split())


def _package_xml() -> set[str]:
    return set(re.findall(r"<(?:exec_|build_|test_)?depend>([^<]+)</", (ROOT / "package.xml")
                          .read_text()))


def _norm(dist: str) -> str:
    return re.sub(r"[-_.]+", "-", dist).lower()


def test_every_third_party_import_is_declared():
    pinned, apt, xml = _pinned(), _apt_packages(), _package_xml()
    dists = importlib.metadata.packages_distributions()
    venv = Path(sys.prefix).resolve()
    problems = []
    for module, files in sorted(_imported().items()):
        where = f"{module} (imported by {sorted(files)[0]})"
        spec = importlib.util.find_spec(module)
        if spec is None or spec.origin is None:
            problems.append(f"{where} is not installed at all")
            continue
        origin = Path(spec.origin).resolve()
        if origin.is_relative_to(venv):
            names = {_norm(d) for d in dists.get(module, [])}
            if not names & pinned:
                problems.append(f"{where} comes from PyPI ({sorted(names)}) but is not "
                                "pinned in requirements.txt")
            continue
        owner = subprocess.run(["dpkg", "-S", str(origin)], capture_output=True, text=True)
        if owner.returncode != 0:
            problems.append(f"{where} is at {origin}, which no Debian package owns")
            continue
        package = owner.stdout.split(":")[0]
        ros_name = package.removeprefix("python3-").replace("-", "_")
        if package not in apt:
            problems.append(f"{where} comes from Debian's {package}, which the Makefile's "
                            "APT_PACKAGES does not install")
        if package not in xml and ros_name not in xml:
            problems.append(f"{where} comes from Debian's {package}, which package.xml "
                            f"does not name (as {package} or {ros_name})")
    assert not problems, "\n".join(problems)


def test_the_check_sees_imports_inside_functions_and_from_imports():
    found = _imported()
    assert "zenoh" in found          # imported inside a function, only for zenoh: URLs
    assert "rospy" in found and "cryptography" in found
    assert not OURS & set(found) and "json" not in found
