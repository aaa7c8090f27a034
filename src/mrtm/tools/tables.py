"""What the tables of docs/ are written from and with (``mrtm.tools.docs``): the results
files, read once each, and the way the docs write a number."""
from __future__ import annotations

import json
from pathlib import Path

__all__ = ["Results", "_n", "_ms", "_x", "_pct", "_table"]   # the tables' modules share them


class Results:
    """The results files under ``root``, read once each; ``get("bench", "a", "b")`` is
    ``bench.json["a"]["b"]``, None where it is missing."""

    FILES = {"bench": "bench.json", "eval": "eval/results.json",
             "differences": "eval/differences.json", "beyond": "eval/beyond.json",
             "bids": "eval/bids.json", "window": "eval/window.json",
             "demo": "demo/summary.json", "mutation": "mutation.json"}

    def __init__(self, root: Path):
        self.root = Path(root)
        self._cache: dict[str, dict] = {}

    def file(self, name: str) -> dict:
        if name not in self._cache:
            path = self.root / self.FILES[name]
            self._cache[name] = json.loads(path.read_text()) if path.exists() else {}
        return self._cache[name]

    def get(self, name: str, *keys):
        value = self.file(name)
        for key in keys:
            if not isinstance(value, dict) or key not in value:
                return None
            value = value[key]
        return value


def _n(value, digits: int = 0, unit: str = "") -> str:
    """A number as the docs write it (thousands separated), or ``-`` when missing."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    text = f"{value:,.{digits}f}" if isinstance(value, (int, float)) else str(value)
    return f"{text}{unit}"


def _ms(value) -> str:
    if value is None:
        return "-"
    if value >= 100:
        return f"{value:,.0f} ms"
    return f"{value:.3f} ms" if value < 1 else f"{value:.2f} ms" if value < 10 else \
        f"{value:.1f} ms"


def _x(a, b) -> str:
    return f"{a / b:.1f}x" if a is not None and b else "-"


def _pct(value, digits: int = 1) -> str:
    return "-" if value is None else f"{100 * value:.{digits}f}%"


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"
