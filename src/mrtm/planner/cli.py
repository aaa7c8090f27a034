"""``mrtm-plan SCENARIO.yaml``: print the topic ranking and selection as JSON.

Exit status 0 with the JSON on stdout; 2 with one line on stderr when the file is not
valid (or cannot be read). See ``docs/scenario.md``.
"""
from __future__ import annotations

import argparse
import json
import logging
import sys

from mrtm.planner.errors import PlannerError
from mrtm.planner.scenario import load_scenario

log = logging.getLogger(__name__)

PROG = "mrtm-plan"
INVALID = 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG, description="Topic selection of the Tour Planner (paper §5.4, Fig. 7) "
                               "on a scenario file; prints the ranking as JSON.")
    parser.add_argument("scenario", help="scenario YAML file (docs/scenario.md)")
    parser.add_argument("--indent", type=int, default=None,
                        help="indent the JSON by this many spaces (default: one line)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run mrtm-plan; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        selection = load_scenario(args.scenario).select()
    except PlannerError as exc:
        print(f"{PROG}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return INVALID
    print(json.dumps(selection.to_dict(), indent=args.indent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
