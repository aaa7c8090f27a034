"""``mrtm-bench``: writes results/bench.json as spec/results.md lays it out.

Run it through ``make bench`` (inside a private network namespace, as the bridge part
starts a roscore, ROS nodes and LCM buses). ``--only bridge|reasoning|security|load|scale``
runs one part; the file keeps the other parts of an earlier run.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
from pathlib import Path

__all__ = ["main"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-bench", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/bench.json")
    parser.add_argument("--only", choices=["bridge", "reasoning", "load", "security", "scale"])
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    out = Path(args.out)
    result = json.loads(out.read_text()) if out.exists() else {}
    result["machine"] = {"cpus": os.cpu_count(), "python": platform.python_version()}
    if args.only in (None, "bridge"):
        from mrtm.benchmarks import bridge
        result["bridge"] = bridge.run()
        print("bridge:", json.dumps(result["bridge"]), flush=True)
    if args.only in (None, "reasoning"):
        from mrtm.kb import bench as kb_bench
        parts = kb_bench.run()
        result.update(parts)
        print("reasoning:", json.dumps(parts["reasoning"]), flush=True)
        print("exchange:", json.dumps(parts["exchange"]), flush=True)
    if args.only in (None, "security"):
        from mrtm.bus.fuzz import fuzz_decoders
        fuzz = fuzz_decoders(100_000, seed=1)
        result["security"] = {"fuzz": {k: fuzz[k] for k in (
            "inputs", "crashes", "seconds", "inputs_per_s", "decoded", "rejected_by_reason")}}
        print("security:", json.dumps(result["security"]), flush=True)
    if args.only in (None, "load"):
        from mrtm.benchmarks import load
        result["load"] = load.run()
        print("load:", json.dumps(result["load"]), flush=True)
    if args.only in (None, "scale"):
        from mrtm.benchmarks import scale
        result["scale"] = scale.run()
        print("scale:", json.dumps(result["scale"]), flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
