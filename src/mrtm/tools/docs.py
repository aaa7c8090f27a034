"""``python -m mrtm.tools.docs``: the figures of docs/ written from the committed results.

Each table in ``docs/*.md`` stands between ``<!-- table: NAME -->`` and ``<!-- end table -->``
and is written by the function of ``TABLES`` of that name from ``results/``: ``bench.json``
(``mrtm.tools.tables_bench``), ``eval/*.json`` (``mrtm.tools.tables_eval``),
``demo/summary.json`` and ``mutation.json`` (here). ``--write`` (``make docs``)
writes them all; ``--check`` exits 1 naming every table that is not what the results give
(``make test`` runs it: tests/foundation/test_docs.py). A figure that is not in the results
is ``-``, with the reason where the results give one.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Callable

from mrtm.paths import ROOT
from mrtm.tools.tables import Results, _n, _pct, _table
from mrtm.tools.tables_bench import (bench, breakdown, exchange, returning, scale,
                                     security_modes, table1, traffic)
from mrtm.tools.tables_eval import (differences, eval_beyond, eval_bids, eval_bound,
                                    eval_exchange_languages, eval_relations, eval_strategies,
                                    eval_window)

__all__ = ["TABLES", "Results", "MARK", "render", "fill", "stale", "main"]

MARK = re.compile(r"(<!-- table: ([a-z0-9_]+) -->\n)(.*?)(<!-- end table -->)", re.S)


# -- the demo and mutation testing -----------------------------------------------------

def demo(r: Results) -> str:
    """docs/running.md: the committed demo day, as its report reads."""
    from mrtm.demo.report import summary_rows
    s = r.file("demo")
    if not s:
        return _table(["the demo day", ""], [["no results/demo/summary.json", "-"]])
    return _table(["the demo day", ""], [[k, v] for k, v in summary_rows(s)
                                         if not k.endswith("'s group at the end")])


def mutation(r: Results) -> str:
    """docs/mutation.md: mutants killed per module, from results/mutation.json."""
    m = r.file("mutation")
    rows = []
    for d in m.get("modules") or []:
        rows.append([f"`{d['module']}`", _n(d.get("mutants")), _n(d.get("killed")),
                     _n(d.get("timed_out")), _n(d.get("survived")), _pct(d.get("killed_share"))])
    return _table(["module", "mutants", "killed", "timed out", "survived",
                   "score (killed + timed out)"], rows)


TABLES: dict[str, Callable[[Results], str]] = {
    f.__name__: f for f in (bench, security_modes, breakdown, table1, exchange, traffic,
                            scale, returning, eval_strategies, eval_bound, eval_window,
                            eval_relations, eval_beyond, eval_bids, eval_exchange_languages,
                            differences, demo, mutation)}


def render(name: str, results: Results) -> str:
    if name not in TABLES:
        raise KeyError(f"no table {name!r} (tables: {', '.join(TABLES)})")
    return TABLES[name](results)


def fill(text: str, results: Results) -> str:
    """``text`` with every marked table written from ``results``."""
    return MARK.sub(lambda m: m.group(1) + render(m.group(2), results) + m.group(4), text)


def stale(docs: Path, results: Results) -> list[str]:
    """``file: table`` for each marked table that the results would write otherwise."""
    out = []
    for path in sorted(Path(docs).glob("*.md")):
        for m in MARK.finditer(path.read_text()):
            if m.group(3) != render(m.group(2), results):
                out.append(f"{path.name}: {m.group(2)}")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mrtm.tools.docs",
                                     description=__doc__.splitlines()[0])
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--write", action="store_true", help="write every table")
    action.add_argument("--check", action="store_true",
                        help="exit 1 naming each table the results would write otherwise")
    parser.add_argument("--docs", type=Path, default=ROOT / "docs")
    parser.add_argument("--results", type=Path, default=ROOT / "results")
    args = parser.parse_args(argv)
    results = Results(args.results)
    if args.check:
        bad = stale(args.docs, results)
        for line in bad:
            print(f"stale table: {line} (make docs writes it from {args.results})")
        return 1 if bad else 0
    for path in sorted(args.docs.glob("*.md")):
        text = path.read_text()
        new = fill(text, results)
        if new != text:
            path.write_text(new)
            print(f"wrote the tables of {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
