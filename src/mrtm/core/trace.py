"""Timestamps of a call's hops in the real processes, for ``make bench``'s breakdown.

Off unless the environment names a folder in ``MRTM_TRACE`` (or ``start`` is called):
then each process keeps ``(where, point, CLOCK_MONOTONIC ns)`` for its first
``MAX_MARKS`` marks and writes them at exit to ``<folder>/<pid>.trace``, one
tab-separated line each. The monotonic clock is the machine's, so the processes of one
host share it and a call's marks can be ordered across them. ``where`` is who marks (an
endpoint's robot and bus); nothing of a call's content is kept. A mark costs a dict
lookup and two array appends when on (16 bytes kept), a test of a global when off.
"""
from __future__ import annotations

import atexit
import os
import time
from array import array
from pathlib import Path

__all__ = ["ENV", "MAX_MARKS", "enabled", "start", "stop", "mark", "read", "write"]

ENV = "MRTM_TRACE"
#: Marks kept at most: a process left tracing stops marking, it never grows.
MAX_MARKS = 32_768

_folder: str | None = None
_codes: dict[tuple[str, str], int] = {}
_which = array("H")
_times = array("q")
_ns = time.monotonic_ns


def enabled() -> bool:
    return _folder is not None


def start(folder) -> None:
    """Trace this process into ``folder`` from now on (what ``MRTM_TRACE`` does at import)."""
    global _folder
    if _folder is None:
        atexit.register(write)
    _folder = str(folder)


def stop() -> None:
    """Stop marking (what is kept stays, for ``write``)."""
    global _folder
    _folder = None


def mark(where: str, point: str) -> None:
    """Note that ``where`` reached ``point`` now (nothing unless tracing is on)."""
    if _folder is not None and len(_times) < MAX_MARKS:
        code = _codes.get((where, point))
        if code is None:
            code = _codes[where, point] = len(_codes)
        _which.append(code)
        _times.append(_ns())


def write() -> Path | None:
    """Write this process's marks (done at exit); the file, or None when off or empty."""
    if _folder is None or not _times:
        return None
    names = {code: key for key, code in _codes.items()}
    path = Path(_folder) / f"{os.getpid()}.trace"
    with open(path, "w") as f:
        f.writelines(f"{names[c][0]}\t{names[c][1]}\t{t}\n" for c, t in zip(_which, _times))
    del _which[:], _times[:]
    return path


def read(folder) -> list[tuple[int, str, str]]:
    """Every process's marks in ``folder``, as ``(ns, where, point)`` in time order."""
    out = []
    for path in Path(folder).glob("*.trace"):
        for line in path.read_text().splitlines():
            where, point, ns = line.split("\t")
            out.append((int(ns), where, point))
    return sorted(out)


if os.environ.get(ENV):
    start(os.environ[ENV])
