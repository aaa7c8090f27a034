"""``mrtm-kb --query SPARQL [FILE.ttl ...]``: answer a SELECT over a robot's knowledge.
``mrtm-kb publish FILE.ttl ...``: publish a content change to the guides
(``mrtm.tools.content``).

Loads the shipped Guided Tour ontology (or ``--ontology``) and the data files, runs the
inference, and prints one row a line, values tab-separated, IRIs in full, literals as
their lexical form, unbound values empty. Exit status 0, 1 on a knowledge-base error
(malformed Turtle, bad query), 2 on bad usage.
"""
from __future__ import annotations

import argparse
import logging
import sys

from mrtm.kb.errors import KbError
from mrtm.kb.kb import KnowledgeBase
from mrtm.kb.vocab import ONTOLOGY_FILE

log = logging.getLogger(__name__)


def _cell(value) -> str:
    if value is None:
        return ""
    return str(value).replace("\\", "\\\\").replace("\t", "\\t").replace("\n", "\\n")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mrtm-kb", description=__doc__.splitlines()[0])
    p.add_argument("--query", required=True, metavar="SPARQL",
                   help="a SELECT query ('-' reads it from stdin); prefixes gt: and : are bound")
    p.add_argument("--ontology", action="append", metavar="FILE.ttl",
                   help=f"ontology file(s) instead of {ONTOLOGY_FILE.name}")
    p.add_argument("-v", "--verbose", action="store_true", help="log what is loaded")
    p.add_argument("files", nargs="*", metavar="FILE.ttl", help="data files to load")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["publish"]:
        from mrtm.tools.content import main as publish
        return publish(argv[1:])
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(name)s: %(message)s")
    query = sys.stdin.read() if args.query == "-" else args.query
    try:
        kb = KnowledgeBase(args.ontology or None)
        for path in args.files:
            kb.load(path)
            log.info("loaded %s", path)
        rows = kb.query(query)
    except KbError as exc:
        print(f"mrtm-kb: {exc}", file=sys.stderr)
        return 1
    out = sys.stdout
    for row in rows:
        out.write("\t".join(_cell(v) for v in row) + "\n")
    out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
