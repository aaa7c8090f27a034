"""`make mutate`: mutation testing (mutmut) of the pure rooms that hold the guarantees.

Each module is mutated on its own, in a scratch copy of the repository under
``build/mutate/<module>/`` (mutmut writes its mutants beside the sources it copies), with
only the test folders that guard it; the results go into ``results/mutation.json``, one
entry per module, so that a run of some modules keeps the others' figures. A surviving
mutant is either killed by a test or listed in ``docs/mutation.md`` with why it is
equivalent; the JSON marks which survivors that file explains.

    python tests/mutation/mutate.py [--modules core/calls.py,...] [--children N] [--resume]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
WORK = ROOT / "build" / "mutate"
RESULTS = ROOT / "results" / "mutation.json"
EXPLAINED = ROOT / "docs" / "mutation.md"

#: module (under src/mrtm) -> the test folders that guard it
MODULES = {
    "core/calls.py": ["tests/core", "tests/bridge"],
    "core/registry.py": ["tests/core", "tests/bridge"],
    "core/locator.py": ["tests/core", "tests/bridge"],
    "core/scheduler.py": ["tests/core"],
    "core/bookings.py": ["tests/core", "tests/bridge"],
    "core/ring.py": ["tests/core", "tests/bridge"],
    "bridge/keeper.py": ["tests/bridge"],
    "collab/protocol.py": ["tests/collab"],
    "collab/roster.py": ["tests/collab"],
    "collab/matching.py": ["tests/collab"],
    "collab/team.py": ["tests/collab"],
    "collab/peers.py": ["tests/collab"],
    "collab/ledger.py": ["tests/collab"],
    "collab/rounds.py": ["tests/collab"],
    "planner/selection.py": ["tests/planner"],
    "planner/delivery.py": ["tests/planner"],
    "kb/engine.py": ["tests/kb"],
    "kb/rules.py": ["tests/kb"],
}
#: Log calls are not mutated: what a log line says is not behaviour a test should pin.
NOT_MUTATED = [r"\blog\.(debug|info|warning|error|exception)\("]
#: What every copy needs besides the sources and the module's tests.
COPIED = ["src", "ontologies", "config", "pytest.ini", "setup.py", "tests/conftest.py",
          "tests/helpers"]
PER_TEST_TIMEOUT_S = 120

_STATUS_SCRIPT = """
import json, sys
from pathlib import Path
from mutmut.mutation.data import SourceFileMutationData
from mutmut.mutation.diff_apply import get_diff_for_mutant
from mutmut.stats import status_by_exit_code
path = Path(sys.argv[1])
m = SourceFileMutationData(path=path)
m.load()
out = {}
for name, code in m.exit_code_by_key.items():
    status = status_by_exit_code[code]
    diff = "" if status == "killed" else get_diff_for_mutant(name, path=path)
    out[name] = {"status": status, "diff": diff}
print(json.dumps(out))
"""


class MutationError(RuntimeError):
    """mutmut could not test a module (its tests fail unmutated, or mutmut broke)."""


def _setup_cfg(module: str, tests: list[str]) -> str:
    lines = ["[mutmut]", "source_paths=src", f"only_mutate=src/mrtm/{module}",
             "pytest_add_cli_args_test_selection="]
    lines += [f"    {t}" for t in tests]
    lines += ["pytest_add_cli_args=", "    -p", "    no:cacheprovider", "    -q",
              f"    --timeout={PER_TEST_TIMEOUT_S}", "do_not_mutate_patterns="]
    lines += [f"    {p}" for p in NOT_MUTATED]
    lines += ["also_copy="] + [f"    {p}" for p in ("ontologies", "config", "pytest.ini",
                                                    "setup.py")]
    return "\n".join(lines) + "\n"


def _copy(dest: Path, tests: list[str]) -> None:
    if dest.exists():
        shutil.rmtree(dest)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.pyc")
    for rel in COPIED + tests:
        src, to = ROOT / rel, dest / rel
        to.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, to, ignore=ignore)
        else:
            shutil.copy2(src, to)


def _changes(diff: str) -> str:
    """The changed lines of a mutmut diff, without its headers."""
    return "\n".join(line for line in diff.splitlines()
                     if line[:1] in "+-" and not line.startswith(("+++", "---")))


def explained() -> dict[str, str]:
    """Mutants docs/mutation.md explains: ``| `name`, `name` ... | change | why |`` table
    rows (one reason for a group of mutants)."""
    if not EXPLAINED.exists():
        return {}
    why = {}
    for names, reason in re.findall(r"^\|([^|]*__mutmut_\d+`[^|]*)\|(?:\\\||[^|])*\|\s*(.+?)\s*\|\s*$",
                                    EXPLAINED.read_text(encoding="utf-8"), re.M):
        for name in re.findall(r"`([^`]+__mutmut_\d+)`", names):
            why[name] = reason
    return why


def run_module(module: str, children: int, only: list[str] | None = None,
               before: dict | None = None, resume: bool = False) -> dict:
    """Mutate one module; with ``only``, test just those mutants (the survivors of
    ``before``, an earlier entry of the same source) and keep the earlier verdicts of the
    rest. ``resume``: go on with a run that stopped (its copy, its tests and the verdicts
    it reached are kept; mutmut tests only the mutants it had not), when the module's
    source is still the one it copied."""
    tests = MODULES[module]
    name = "mrtm." + module[:-3].replace("/", ".")
    work = WORK / module[:-3].replace("/", ".")
    copied = work / "src" / "mrtm" / module
    resumed = resume and copied.exists()       # else there is nothing to go on with
    if resumed:
        if copied.read_bytes() != (ROOT / "src" / "mrtm" / module).read_bytes():
            raise MutationError(f"{module} changed since the run being resumed: run it "
                                "whole")
    else:
        _copy(work, tests)
    (work / "setup.cfg").write_text(_setup_cfg(module, tests), encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    mutmut = Path(sys.executable).with_name("mutmut")
    started, rerun = time.monotonic(), None
    with open(work / "mutmut.log", "w", encoding="utf-8") as log:
        proc = subprocess.run([str(mutmut), "run", "--max-children", str(children),
                               *(only or [])],
                              cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
    took = time.monotonic() - started
    if proc.returncode != 0:
        tail = (work / "mutmut.log").read_text(encoding="utf-8", errors="replace")[-2000:]
        raise MutationError(f"mutmut failed on {module} (exit {proc.returncode}), see "
                            f"{work / 'mutmut.log'}:\n{tail}")
    status = json.loads(subprocess.run(
        [sys.executable, "-c", _STATUS_SCRIPT, f"src/mrtm/{module}"], cwd=work, env=env,
        check=True, capture_output=True, text=True).stdout)
    if only is not None:
        kept = {s["mutant"] for s in before["surviving"]}
        unchecked = [n for n, s in status.items() if s["status"] == "not checked"]
        if any(n in kept for n in unchecked) or len(status) != before["mutants"]:
            raise MutationError(f"{module} changed since the run being completed: run it "
                                f"whole")
        for n in unchecked:                 # killed or timed out in the earlier run
            status[n] = {"status": "earlier", "diff": ""}
        rerun, took = took, before["run_s"]      # run_s stays the whole module's run
    counts: dict[str, int] = {}
    for item in status.values():
        counts[item["status"]] = counts.get(item["status"], 0) + 1
    if counts.pop("earlier", 0):
        counts["killed"] = counts.get("killed", 0) + before["killed"]
        counts["timeout"] = counts.get("timeout", 0) + before["timed_out"]
    why = explained()
    surviving = [{"mutant": n, "status": s["status"], "change": _changes(s["diff"]),
                  "equivalent_because": why.get(n)}
                 for n, s in sorted(status.items(), key=lambda kv: _order(kv[0]))
                 if s["status"] not in ("killed", "timeout", "earlier")]
    total = len(status)
    killed, timed_out = counts.get("killed", 0), counts.get("timeout", 0)
    return {"module": name, "file": f"src/mrtm/{module}", "tests": tests,
            "mutants": total, "killed": killed, "survived": counts.get("survived", 0),
            "timed_out": timed_out, "no_tests": counts.get("no tests", 0),
            "other": {k: v for k, v in counts.items()
                      if k not in ("killed", "survived", "timeout", "no tests")},
            "killed_share": round((killed + timed_out) / total, 4) if total else None,
            "unexplained": sum(1 for s in surviving if not s["equivalent_because"]),
            "run_s": round(took, 1),
            **({"survivors_rerun_s": round(rerun, 1)} if rerun is not None else {}),
            **({"resumed": True} if resumed and only is None else {}),   # run_s: its last part
            "surviving": surviving}


def _order(mutant: str):
    base, _, n = mutant.rpartition("__mutmut_")
    return base, int(n) if n.isdigit() else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modules", default=",".join(MODULES),
                    help="comma-separated modules under src/mrtm (default: all)")
    ap.add_argument("--children", type=int, default=2, help="mutants tested at once")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--survivors", action="store_true",
                    help="test again only the survivors in --out (after new tests)")
    ap.add_argument("--resume", action="store_true",
                    help="go on with a run that stopped (a module whose source is unchanged)")
    ap.add_argument("--explain", action="store_true",
                    help="only read docs/mutation.md again into --out (no mutants run)")
    args = ap.parse_args(argv)
    if args.explain:
        return _explain(args.out)
    modules = [m.strip() for m in args.modules.split(",") if m.strip()]
    unknown = [m for m in modules if m not in MODULES]
    if unknown:
        ap.error(f"unknown module(s) {unknown}; known: {', '.join(MODULES)}")
    old = json.loads(args.out.read_text()) if args.out.exists() else {}
    results = {m["file"]: m for m in old.get("modules", [])}
    failed = []
    for module in modules:
        print(f"mutating src/mrtm/{module} ...", flush=True)
        before = results.get(f"src/mrtm/{module}")
        only = None
        if args.survivors and before:
            only = [s["mutant"] for s in before["surviving"]]
            if not only:
                continue
        try:
            entry = run_module(module, args.children, only, before, args.resume)
        except MutationError as exc:
            print(exc, file=sys.stderr, flush=True)
            failed.append(module)
            continue
        results[entry["file"]] = entry
        print(f"  {entry['mutants']} mutants, {entry['killed']} killed, "
              f"{entry['timed_out']} timed out, {entry['survived']} survived "
              f"({entry['unexplained']} not explained), {entry['no_tests']} without tests: "
              f"{100 * (entry['killed_share'] or 0):.1f}% in {entry['run_s']:.0f} s",
              flush=True)
        if args.out.exists():                # another run may have written meanwhile
            results = {**{m["file"]: m for m in json.loads(args.out.read_text())["modules"]},
                       entry["file"]: entry}
        ordered = [results[f"src/mrtm/{m}"] for m in MODULES if f"src/mrtm/{m}" in results]
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({
            "tool": "mutmut " + _mutmut_version(),
            "target_killed_share": 0.85,
            "killed_share_is": "(killed + timed out) / mutants, per module",
            "not_mutated": NOT_MUTATED,
            "run_s": round(sum(m["run_s"] for m in ordered), 1),
            "modules": ordered}, indent=1) + "\n")
    if failed:
        print(f"not mutated: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


def _explain(out: Path) -> int:
    """Mark again which survivors docs/mutation.md explains; print the results table."""
    data = json.loads(out.read_text())
    why = explained()
    for entry in data["modules"]:
        for s in entry["surviving"]:
            s["equivalent_because"] = why.get(s["mutant"])
        entry["unexplained"] = sum(1 for s in entry["surviving"] if not s["equivalent_because"])
    out.write_text(json.dumps(data, indent=1) + "\n")
    print("| module | mutants | killed | timed out | survived | explained | killed share | run |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for e in data["modules"]:
        print(f"| {e['module']} | {e['mutants']} | {e['killed']} | {e['timed_out']} | "
              f"{e['survived'] + e['no_tests']} | {len(e['surviving']) - e['unexplained']} | "
              f"{100 * e['killed_share']:.1f}% | {e['run_s'] / 60:.0f} min |")
    return 0


def _mutmut_version() -> str:
    from importlib.metadata import version
    return version("mutmut")


if __name__ == "__main__":
    sys.exit(main())
