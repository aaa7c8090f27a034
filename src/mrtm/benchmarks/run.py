"""``mrtm-bench``: writes results/bench.json as docs/results.md lays it out.

Run it through ``make bench`` (inside a private network namespace, as the bridge part
starts a roscore, ROS nodes and LCM buses). ``--only PART`` runs one part (bridge,
bridge_zenoh, security_modes, reasoning, security, load, load_zenoh, scale, guide_day,
bandwidth, discovery, returning); the file keeps the other parts of an earlier run. ``bandwidth`` plays the demo
day and reads its team-bus log (``mrtm.benchmarks.bandwidth``). ``reasoning`` is Table 1, measured by
``mrtm.evaluation.table1``: it writes ``reasoning``, ``exchange`` and ``table1``, which
``make eval`` reuses. Each transport's figures are measured in the same run as the
other's (``bridge`` and ``bridge_zenoh``, ``load`` and ``load_zenoh``).
"""
from __future__ import annotations

import argparse
import faulthandler
import json
import logging
import os
import platform
import sys
from pathlib import Path

__all__ = ["main"]


class _Results(dict):
    """bench.json as it fills: written again as each part is done, so that a part that
    fails (or crashes the process) keeps what the others measured."""

    def __init__(self, out: Path):
        super().__init__(json.loads(out.read_text()) if out.exists() else {})
        self.out = out

    def __setitem__(self, key, value):
        super().__setitem__(key, value)
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self.out.write_text(json.dumps(self, indent=2) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mrtm-bench", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/bench.json")
    parser.add_argument("--only", choices=["bridge", "bridge_zenoh", "security_modes",
                                           "reasoning", "load", "load_zenoh", "security",
                                           "scale", "guide_day", "bandwidth",
                                           "discovery", "returning"])
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    faulthandler.enable()               # a crash in a C extension names its Python stack
    out = Path(args.out)
    result = _Results(out)
    result["machine"] = {"cpus": os.cpu_count(), "python": platform.python_version()}
    for part, transport in (("bridge", "lcm"), ("bridge_zenoh", "zenoh")):
        if args.only in (None, part):
            from mrtm.benchmarks import bridge
            result[part] = bridge.run(transport)
            print(f"{part}:", json.dumps(result[part]), flush=True)
    if args.only in (None, "security_modes"):
        from mrtm.benchmarks import bridge, hops
        modes = {"team_hmac": result["bridge"] if args.only is None else bridge.run(),
                 "per_robot": bridge.run(security="per_robot")}
        result["security_modes"] = {name: {
            "p50_ms": r["tank_to_cobot_rtt_ms"]["p50"], "p99_ms": r["tank_to_cobot_rtt_ms"]["p99"],
            "calls_s": r["throughput_calls_s"], "cobot_rss_mb": r["mrtm_rss_mb"]["cobot"],
            "tank_rss_mb": r["mrtm_rss_mb"]["tank"],
            # a call's four signatures and four verifications, from its breakdown
            "sign_and_verify_p50_ms": hops.group(r["breakdown"]["steps"], hops.SECURITY)[
                "security"]} for name, r in modes.items()}
        print("security_modes:", json.dumps(result["security_modes"]), flush=True)
    if "bridge" in result and "bridge_zenoh" in result:
        result["bridge_zenoh"]["p50_over_lcm"] = round(
            result["bridge_zenoh"]["tank_to_cobot_rtt_ms"]["p50"]
            / result["bridge"]["tank_to_cobot_rtt_ms"]["p50"], 2)
    if args.only in (None, "reasoning"):
        from mrtm.evaluation import table1
        result["table1"] = table1.measure()
        result.update(table1.bench_sections(result["table1"]))
        print(table1.format_table(result["table1"]), flush=True)
        print("exchange:", json.dumps(result["exchange"]), flush=True)
    if args.only in (None, "security"):
        from mrtm.benchmarks.fuzz import fuzz_decoders
        fuzz = fuzz_decoders(100_000, seed=1)
        result["security"] = {"fuzz": {k: fuzz[k] for k in (
            "inputs", "crashes", "seconds", "inputs_per_s", "decoded", "rejected_by_reason")}}
        print("security:", json.dumps(result["security"]), flush=True)
    for part, transport in (("load", "lcm"), ("load_zenoh", "zenoh")):
        if args.only in (None, part):
            from mrtm.benchmarks import load
            result[part] = load.run(team_transport=transport)
            print(f"{part}:", json.dumps(result[part]), flush=True)
    if args.only in (None, "scale"):
        from mrtm.benchmarks import scale
        result["scale"] = scale.run()
        print("scale:", json.dumps(result["scale"]), flush=True)
    if args.only in (None, "guide_day"):
        from mrtm.benchmarks import guide_day
        result["guide_day"] = guide_day.run()
        print("guide_day:", json.dumps({k: result["guide_day"][k]["heap_mb_each_hour"]
                                        for k in ("housekeeping", "baseline")}), flush=True)
    if args.only in (None, "bandwidth"):
        from mrtm.benchmarks import bandwidth
        result["bandwidth"] = bandwidth.run()
        print("bandwidth:", json.dumps({k: v for k, v in result["bandwidth"].items()
                                        if k != "by_method"}), flush=True)
    if args.only in (None, "returning"):
        from mrtm.benchmarks import returning
        result["returning"] = returning.run()
        print("returning:", json.dumps(result["returning"]), flush=True)
    if args.only in (None, "discovery"):
        from mrtm.benchmarks import discovery
        result["discovery"] = discovery.run()
        print("discovery:", json.dumps(result["discovery"]), flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
