"""The documents stay true: every table in docs/ is what the committed results give
(mrtm.tools.docs), every link between documents leads somewhere, nothing cites a path a
clone does not have, and the README stays a first page."""
import re
import subprocess
from pathlib import Path

from mrtm.tools import docs

ROOT = Path(__file__).resolve().parents[2]
README_MAX_LINES = 200


def test_every_table_in_docs_is_what_the_committed_results_give():
    results = docs.Results(ROOT / "results")
    assert docs.stale(ROOT / "docs", results) == [], "run make docs"
    marked = {m.group(2) for path in (ROOT / "docs").glob("*.md")
              for m in docs.MARK.finditer(path.read_text())}
    assert marked == set(docs.TABLES), "every table is in a document, once named"


def test_a_table_that_no_longer_matches_its_results_is_found(tmp_path):
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "page.md"
    page.write_text("<!-- table: exchange -->\n| old |\n<!-- end table -->\n")
    results = docs.Results(ROOT / "results")
    assert docs.stale(tmp_path / "docs", results) == ["page.md: exchange"]
    page.write_text(docs.fill(page.read_text(), results))
    assert docs.stale(tmp_path / "docs", results) == []


def test_the_readme_is_a_first_page():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) < README_MAX_LINES, len(lines)
    text = "\n".join(lines)
    assert "make test" in text and "make demo" in text


def _tracked() -> list[Path]:
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout.split()
    return [ROOT / f for f in out if (ROOT / f).is_file()]


def test_no_file_cites_a_path_outside_the_repository():
    outside = re.compile(r"\.\./" + "shared" + r"|(^|[^a-z/])" + "spec" + r"/[a-z-]+\.md")
    found = []
    for path in _tracked():
        if path.suffix in (".png", ".jar", ".bag", ".lcmlog") or path == Path(__file__):
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        found += [f"{path.relative_to(ROOT)}:{i}" for i, line in enumerate(text.splitlines(), 1)
                  if outside.search(line)]
    assert found == []


def test_every_link_between_documents_leads_somewhere():
    broken = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            if not (page.parent / target.split("#")[0]).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert broken == []
