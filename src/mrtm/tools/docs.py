"""``python -m mrtm.tools.docs``: the figures of docs/ written from the committed results.

Each table in ``docs/*.md`` stands between ``<!-- table: NAME -->`` and ``<!-- end table -->``
and is written by the function of ``TABLES`` of that name from ``results/`` (``bench.json``,
``eval/*.json``, ``demo/summary.json``, ``mutation.json``). ``--write`` (``make docs``)
writes them all; ``--check`` exits 1 naming every table that is not what the results give
(``make test`` runs it: tests/foundation/test_docs.py). A figure that is not in the results
is ``-``, with the reason where the results give one.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Callable

from mrtm.paths import ROOT

__all__ = ["TABLES", "render", "fill", "stale", "main"]

MARK = re.compile(r"(<!-- table: ([a-z0-9_]+) -->\n)(.*?)(<!-- end table -->)", re.S)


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


# -- formatting ------------------------------------------------------------------------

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


# -- benchmarks ------------------------------------------------------------------------

def bench(r: Results) -> str:
    """docs/benchmarks.md: the bridge on both transports, memory, traffic, load, fuzz."""
    b, z = r.get("bench", "bridge") or {}, r.get("bench", "bridge_zenoh") or {}
    rows = []

    def p(d, key, q="p50"):
        return (d.get(key) or {}).get(q)
    for name, d in (("LCM", b), ("Zenoh", z)):
        rows.append([f"Tank -> CoBot bridged call, {name}, p50 / p99",
                     f"{_ms(p(d, 'tank_to_cobot_rtt_ms'))} / {_ms(p(d, 'tank_to_cobot_rtt_ms', 'p99'))}",
                     "p99 <= 10 ms" + ("" if name == "LCM" else
                                       f"; {_x(p(d, 'tank_to_cobot_rtt_ms'), p(b, 'tank_to_cobot_rtt_ms'))} LCM's p50")])
    for name, d in (("LCM", b), ("Zenoh", z)):
        rows.append([f"CoBot -> Tank bridged call (Speech.say), {name}, p50",
                     _ms(p(d, "cobot_to_tank_rtt_ms")), ""])
    rows.append(["direct rospy call, persistent connection, p50 (each run)",
                 f"{_ms(p(b, 'direct_ros_rtt_ms'))} / {_ms(p(z, 'direct_ros_rtt_ms'))}",
                 f"bridged: {_x(p(b, 'tank_to_cobot_rtt_ms'), p(b, 'direct_ros_rtt_ms'))} "
                 "direct on LCM"])
    rows.append(["direct rospy call, rospy's default proxy, p50",
                 _ms(p(b, "direct_ros_default_proxy_rtt_ms")), "(a new connection a call)"])
    for name, d, rt in (("LCM", b, "lcm_round_trip_ms"), ("Zenoh", z, "zenoh_round_trip_ms")):
        rows.append([f"floor on {name}: direct + 2 bare round trips ({_ms(p(d, rt))} each)",
                     _ms(d.get("bridged_floor_ms")),
                     f"bridged: {_x(p(d, 'tank_to_cobot_rtt_ms'), d.get('bridged_floor_ms'))} "
                     "its floor"])
    rows.append(["throughput, 8 concurrent callers, LCM / Zenoh",
                 f"{_n(b.get('throughput_calls_s'))} / {_n(z.get('throughput_calls_s'))} calls/s",
                 ">= 500"])
    for name, d in (("LCM", b), ("Zenoh", z)):
        rss = d.get("mrtm_rss_mb") or {}
        rows.append([f"MRTM memory (RSS) after a load, {name}: Tank / CoBot",
                     f"{_n(rss.get('tank'), 1)} / {_n(rss.get('cobot'), 1)} MB",
                     "<= 40 MB" if name == "LCM" else ""])
    rows.append(["idle team-bus traffic, signed, per robot (LCM / Zenoh)",
                 f"{_n(b.get('idle_bus_bytes_s_per_robot'), 1)} / "
                 f"{_n(z.get('idle_bus_bytes_s_per_robot'), 1)} B/s", "<= 200 B/s"])
    for key, name in (("load", "LCM"), ("load_zenoh", "Zenoh")):
        d = r.get("bench", key) or {}
        rss = d.get("mrtm_rss_mb") or {}
        rows.append([f"{_n(d.get('robots'))} MRTMs, {_n(d.get('calls_s'))} calls/s for "
                     f"{_n(d.get('seconds'))} s, {name}",
                     f"{_n(d.get('calls'))} calls, {_n(d.get('replies_lost'))} lost, "
                     f"p50 {_ms(p(d, 'rtt_ms'))}, p99 {_ms(p(d, 'rtt_ms', 'p99'))}, RSS "
                     f"+{_n(rss.get('max_growth'), 1)} MB", ">= 200 calls/s, nothing lost"])
    fuzz = r.get("bench", "security", "fuzz") or {}
    rows.append(["decoder fuzz", f"{_n(fuzz.get('inputs'))} inputs in "
                 f"{_n(fuzz.get('seconds'), 1)} s, {_n(fuzz.get('crashes'))} crashes",
                 ">= 100,000, no crash"])
    return _table(["figure", "measured", "target or baseline (same run)"], rows)


def security_modes(r: Results) -> str:
    """docs/benchmarks.md and operators.md: a bridged call under the team key and under
    per-robot identity."""
    modes = r.get("bench", "security_modes") or {}
    labels = {"team_hmac": "team key (HMAC-SHA256)", "per_robot": "per-robot identity (Ed25519; a call's messages: "
              "the pair's HMAC)"}
    base = (modes.get("team_hmac") or {}).get("p50_ms")
    rows = [[labels.get(name, name), _ms(m.get("p50_ms")), _ms(m.get("p99_ms")),
             _n(m.get("calls_s")), _n(m.get("cobot_rss_mb"), 1) + " MB",
             _x(m.get("p50_ms"), base), _ms(m.get("sign_and_verify_p50_ms"))]
            for name, m in modes.items()]
    return _table(["team bus signed by", "p50", "p99", "calls/s", "CoBot RSS",
                   "p50 / team key's", "its signing and verifying (breakdown)"], rows)


def breakdown(r: Results) -> str:
    """docs/benchmarks.md: where a bridged call's time goes, step by step, on both buses."""
    from mrtm.benchmarks import hops
    runs = {"LCM": r.get("bench", "bridge", "breakdown") or {},
            "Zenoh": r.get("bench", "bridge_zenoh", "breakdown") or {}}
    steps: dict[str, dict[str, float]] = {}
    for name, b in runs.items():
        for step in b.get("steps") or ():
            steps.setdefault(step["step"], {})[name] = step["ms"]["p50"]
    rows = [[step, *(_ms(by.get(name)) for name in runs)] for step, by in steps.items()]
    kinds = {name: hops.group(b.get("steps") or [], hops.KINDS) for name, b in runs.items()}
    for kind in [*hops.KINDS, "other"]:
        if any(kinds[name].get(kind) for name in runs):
            rows.append([f"**all {kind}**", *(_ms(kinds[name].get(kind)) for name in runs)])
    rows.append(["**the steps' medians, added**",
                 *(_ms(b.get("sum_of_step_p50_ms")) for b in runs.values())])
    rows.append(["**the traced calls' median** (calls on the common path, of all)",
                 *(f"{_ms((b.get('call_ms') or {}).get('p50'))} "
                   f"({_n(b.get('on_the_common_path'))} of {_n(b.get('calls'))})"
                   for b in runs.values())])
    return _table(["step of a Tank -> CoBot call (p50)", *runs], rows)


def table1(r: Results) -> str:
    """docs/benchmarks.md: Table 1 (paper §6.2) beside the paper's figures."""
    t = r.get("bench", "table1") or {}
    o, g, base = t.get("ontology") or {}, t.get("generated") or {}, t.get("baseline") or {}
    po = (t.get("paper") or {}).get("ontology") or {}
    pg = (t.get("paper") or {}).get("generated") or {}
    rows = [
        ["the ontology (316 classes, 212 object, 47 data properties): initialisation",
         f"{_ms(o.get('init_ms'))} cold, {_ms(o.get('init_cached_ms'))} cached", _ms(po.get("init_ms")),
         "-"],
        ["a generated building: initialisation", _ms(g.get("init_ms")), _ms(pg.get("init_ms")),
         _ms(base.get("full_owlrl_init_ms"))],
        ["inference after a new guided tour, mean (p50)",
         f"{_ms(g.get('execution_ms_avg'))} ({_ms(g.get('execution_ms_p50'))})",
         _ms(pg.get("execution_ms_avg")), _ms(base.get("full_owlrl_update_ms_avg"))],
        ["individuals in a generated building (with its tours)",
         f"{_n(g.get('individuals'), 1)} ({_n(g.get('individuals_with_tours'), 1)})",
         _n(pg.get("individuals")), ""],
    ]
    return _table(["Table 1", "ours", "paper (2012)", "baseline: full owlrl closure"], rows)


def exchange(r: Results) -> str:
    """docs/knowledge.md: what an exchange delta costs on the bus."""
    e = r.get("bench", "exchange") or {}
    return _table(["context delta", "bytes"], [
        [f"first exchange ({_n(e.get('first_delta_tours'))} tours)", _n(e.get("bytes_first_delta"))],
        ["per new tour after it", _n(e.get("bytes_per_new_tour"), 1)],
        ["nothing new", _n(e.get("bytes_nothing_new"))]])


def traffic(r: Results) -> str:
    """docs/benchmarks.md: discovery, calls on the bus, the demo day's traffic, a day's heap."""
    rows = []
    for team in r.get("bench", "discovery", "teams") or []:
        rows.append([f"discovery, a team of {team.get('robots')} MRTMs",
                     f"idle {_n(team.get('idle_bytes_s_per_robot'), 1)} B/s a robot; a "
                     f"newcomer sees everyone in {_n(team.get('newcomer_sees_all_s'), 2)} s; "
                     f"its probe's burst {_n(team.get('probe_burst_bytes'))} B in "
                     f"{_n(team.get('probe_burst_messages'))} messages",
                     "within 2 announce periods; idle <= 200 B/s"])
    bw = r.get("bench", "bandwidth") or {}
    if bw:
        rows.append(["a bridged call on the team bus, the demo day's calls, mean",
                     f"{_n(bw.get('bytes_per_call'))} B", "paper: at most 1 Kb/s during calls"])
        rows.append(["the team bus during the demo day, busiest second",
                     f"{_n(bw.get('demo_peak_bytes_s'))} B/s", "paper: no continuous traffic"])
    day = r.get("bench", "guide_day") or {}
    for key, what in (("housekeeping", "forgetting and compaction on"),
                      ("baseline", "without forgetting and compaction")):
        hours = (day.get(key) or {}).get("heap_mb_each_hour") or []
        if hours:
            rows.append([f"two guides' Python heap over {len(hours)} simulated hours ({what})",
                         f"{_n(hours[0], 1)} -> {_n(hours[-1], 1)} MB (max "
                         f"{_n(max(hours), 1)})", "flat" if key == "housekeeping" else ""])
    return _table(["figure", "measured", "target"], rows)


def scale(r: Results) -> str:
    """docs/knowledge.md: a month of twenty guides, at its start and its end."""
    s = r.get("bench", "scale") or {}
    start, end = s.get("start") or {}, s.get("end") or {}
    fields = [("kb_rss_mb", "knowledge base memory, one robot", "MB", 1, "<= 150 MB"),
              ("export_nothing_new_ms", "export, nothing new", "ms", 2, "<= 5 ms"),
              ("export_10_new_ms", "export, 10 new tours", "ms", 2, "<= 10 ms"),
              ("newcomer_import_ms", "a newcomer's full import", "ms", 0, "<= 2,000 ms"),
              ("record_tour_worst_ms", "worst record_tour of the day, wall", "ms", 1,
               "<= 20 ms")]
    rows = [[what, _n(start.get(k), d, " " + unit), _n(end.get(k), d, " " + unit), target]
            for k, what, unit, d, target in fields]
    shipped = s.get("shipped_per_tour_told") or {}
    if shipped:
        rows.append(["tour records shipped per tour told, " + " / ".join(shipped) + " robots",
                     " / ".join(_n(v, 1) for v in shipped.values()), "", "<= robots - 1"])
    nights = s.get("kb_rss_mb_each_night") or []
    if nights:
        rows.append(["knowledge base memory after each night's compaction", "",
                     f"{_n(min(nights), 1)} to {_n(max(nights), 1)} MB", "<= 150 MB"])
    rows.append(["worst record_tour over the month, wall (CPU)", "",
                 f"{_ms(s.get('record_tour_worst_ms_month'))} "
                 f"({_ms(s.get('record_tour_worst_cpu_ms_month'))})", "<= 20 ms"])
    rows.append(["longest compaction (a day's tours)", "", _ms(s.get("compact_ms_max")), ""])
    plan = s.get("planning") or {}
    matching = plan.get("matching_others_knowledge_ms") or {}
    if matching:
        rows.append(["others'-knowledge matching, groups of " + " / ".join(matching),
                     " / ".join(_ms(v) for v in matching.values()), "", "80: < 100 ms"])
    if plan:
        rows.append([f"plan_delivery, {_n(plan.get('plan_delivery_stops'))} stops "
                     f"({_n(plan.get('offices_per_floor'))} offices a floor)",
                     f"{_ms(plan.get('plan_delivery_ms'))} (comparing every place: "
                     f"{_ms(plan.get('plan_delivery_compare_all_ms'))})", "", "< 50 ms"])
        rows.append(["first plan on the building graph, the same building",
                     _ms(plan.get("first_plan_building_graph_ms")), "", ""])
    return _table([f"{_n(s.get('guides'))} guides, {_n(s.get('days'))} days, "
                   f"{_n(s.get('tours_per_guide_day'))} tours a guide a day",
                   "the month's start", "its end", "target"], rows)


# -- evaluation ------------------------------------------------------------------------

_LABELS = {"random": "random (alphabetical topics)", "ordered": "ordered (ContentGain)",
           "interests": "exchange by interests, once",
           "own_knowledge": "own knowledge, on every shared floor",
           "others_knowledge": "others' knowledge, on every shared floor",
           "own_knowledge_paper": "own knowledge by the paper's rule"}


def _spread(s: dict, digits: int = 1) -> str:
    return (f"{100 * s['mean']:.{digits}f}% ± {100 * s['sd']:.{digits}f} "
            f"[{100 * s['min']:.{digits}f}, {100 * s['max']:.{digits}f}]")


def eval_strategies(r: Results) -> str:
    """docs/evaluation.md: each strategy over the seeds."""
    seeds = r.get("eval", "seeds") or {}
    rows = []
    for name, s in (seeds.get("strategies") or {}).items():
        t = s["transfers_per_participant"]
        rows.append([_LABELS.get(name, name), _spread(s["coverage"]),
                     f"{100 * s['coverage_strict']['mean']:.1f}% ± "
                     f"{100 * s['coverage_strict']['sd']:.1f}",
                     f"{t['mean']:.2f} ± {t['sd']:.2f}",
                     _pct((s.get("least_served_coverage") or {}).get("mean"))])
    head = (f"strategy ({seeds.get('seeds')} seeds of {seeds.get('sets_per_seed')} sets: "
            "mean ± sd [min, max])")
    return _table([head, "coverage (the paper's metric)", "strict", "transfers a participant",
                   "least-served participant"], rows)


def eval_bound(r: Results) -> str:
    """docs/evaluation.md: each strategy against the best coverage possible on its sets."""
    b = r.get("eval", "bound") or {}
    models = b.get("models") or {}
    rows = []
    for name, s in (b.get("strategies") or {}).items():
        per_seed = s["share_of_best_per_seed"]
        own = models.get(s["own_bound"], {})
        rows.append([_LABELS.get(name, name), _pct(s["share_of_best"]),
                     f"[{100 * min(per_seed):.1f}, {100 * max(per_seed):.1f}]",
                     f"{s['points_below_best']:.1f}",
                     f"{s['own_bound']} ({_pct(own.get('coverage'))}): "
                     f"{_pct(s['share_of_own_bound'])}"])
    head = f"strategy ({len(models.get('moves', {}).get('coverage_per_set', []))} sets)"
    return _table([head, "share of the best possible", "per seed [min, max]",
                   "points below it", "share of its own bound"], rows)


def eval_window(r: Results) -> str:
    """docs/evaluation.md: each strategy in tour windows, against the travel-free bound."""
    study = r.get("window", "windows") or {}
    names = list(next(iter(study.values()))["strategies"]) if study else []
    rows = []
    for m, w in study.items():
        told = max(s["told_per_guide"] for s in w["strategies"].values())
        rows.append([f"{m} min", _pct(w["bound"]["moves"]["coverage"]),
                     f"{told:.0f} of {w['items_per_guide'][1]}",
                     *(_pct(w["strategies"][n]["coverage"]) for n in names)])
    return _table(["window", "bound (no travel)", "items a guide tells (most), of the "
                   "bound's", *(_LABELS.get(n, n).split(",")[0] for n in names)], rows)


def eval_relations(r: Results) -> str:
    """docs/evaluation.md: how often each of the paper's relations holds, and the gaps."""
    seeds = r.get("eval", "seeds") or {}
    gaps = seeds.get("gaps") or {}
    gap_of = {"interests_over_ordered": "interests_minus_ordered",
              "own_knowledge_over_interests": "own_knowledge_minus_interests",
              "others_knowledge_over_interests": "others_knowledge_minus_interests"}
    rows = []
    for name, rel in (seeds.get("relations") or {}).items():
        g = gaps.get(gap_of.get(name, ""))
        rows.append([rel["what"], f"{rel['holds']} of {rel['of']} seeds",
                     f"{100 * g['mean']:+.1f} [{100 * g['min']:+.1f}, {100 * g['max']:+.1f}]"
                     if g else ""])
    return _table(["the paper's relation", "holds on", "gap (points), mean [min, max]"], rows)


def eval_beyond(r: Results) -> str:
    """docs/evaluation.md: more robots and larger groups, and the transfer-cost trade-off."""
    b = r.get("beyond") or {}
    rows = []
    pick = b.get("tradeoff_pick") or {}
    if pick:
        rows.append([f"{_LABELS.get(pick.get('strategy'), pick.get('strategy'))}, transfer "
                     f"cost {_n(pick.get('transfer_cost'))}",
                     f"{_pct(pick.get('coverage'))} (best {_pct(pick.get('best_coverage'))})",
                     f"{_n(pick.get('transfers_per_participant'), 2)} (best "
                     f"{_n(pick.get('best_transfers_per_participant'), 2)})", ""])
    grown = b.get("scale") or {}
    for key, what in (("robots", "{} robots x 5"), ("groups", "2 robots x {}")):
        for size, s in ((grown.get(key) or {}).get("others_knowledge") or {}).items():
            rows.append([f"others' knowledge, {what.format(size)}",
                         f"{_pct(s.get('coverage'))} (strict {_pct(s.get('coverage_strict'))})",
                         _n(s.get("transfers_per_participant"), 2),
                         _pct(s.get("least_served_coverage"))])
    return _table(["setting (first seed's sets)", "coverage", "transfers a participant",
                   "least-served participant"], rows)


def differences(r: Results) -> str:
    """docs/differences.md: each measured difference against the paper's way."""
    d = r.get("differences") or {}
    rows = []
    for row in d.get("rows", []):
        for name, entry in row["strategies"].items():
            for label, alt in entry.items():
                if label == "ours":
                    continue
                ours = entry["ours"]
                rows.append([row["name"], _LABELS.get(name, name).split(",")[0], label,
                             f"{_pct(ours['coverage'])} -> {_pct(alt['coverage'])}",
                             f"{100 * alt['coverage_change']:+.1f}",
                             f"{ours['tour_length_s'] / 60:.1f} -> "
                             f"{alt['tour_length_s'] / 60:.1f}"])
    return _table([f"difference ({_n(d.get('sets'))} sets)", "strategy", "the alternative",
                   "coverage: ours -> it", "points", "tour (min): ours -> it"], rows)


def returning(r: Results) -> str:
    """docs/benchmarks.md: what one guide keeps of returning visitors over a month."""
    b = r.get("bench", "returning") or {}
    return _table(["a month of 20 guides, every visitor returning", "kept by one guide",
                   "a record noted (p50)"], [
        [f"{_n(b.get('visitors'))} visitors of {_n(b.get('items_each'))} items: the history",
         _n(b.get("history_mb"), 1, " MB"), _n(b.get("record_us_p50"), 1, " µs")],
        ["the same as a mapping of mappings (baseline, same run)",
         _n(b.get("baseline_plain_mb"), 1, " MB"), _n(b.get("baseline_record_us_p50"), 1,
                                                       " µs")]])


_BOOKINGS = {"first_free_any": "first free, whatever it speaks (before languages)",
             "first_free": "first free that speaks the group's language",
             "bids": "bids (the guides' quotes, coverage first)",
             "bids_planned": "bids on planned tours (the most a quote can pick)"}


def eval_bids(r: Results) -> str:
    """docs/evaluation.md: a day at the desk, by booking."""
    b = r.file("bids")
    days = (b.get("config") or {}).get("seeds")
    rows = [[_BOOKINGS.get(name, name),
             f"{_pct(e['coverage'])} [{_pct(e['coverage_min'])}, {_pct(e['coverage_max'])}]",
             f"{e['mean_wait_s'] / 60:.1f} min", f"{e['worst_wait_s'] / 60:.1f} min",
             _pct(e["in_language"]), _pct(e["with_a_choice"], 0)]
            for name, e in (b.get("bookings") or {}).items()]
    d = b.get("bids_over_first_free")
    if d:
        rows.append(["bids over first free in the language", f"{d['coverage_points']:+.1f} "
                     f"points (ahead on {d['days_ahead']} of {d['days']} days)",
                     f"{d['mean_wait_s']:+.0f} s", "", "", ""])
    return _table([f"booking ({_n(days)} days)", "coverage in their language [days' min, max]",
                   "mean wait", "worst wait", "toured in their language",
                   "bookings with a choice"], rows)


def eval_exchange_languages(r: Results) -> str:
    """docs/evaluation.md: the exchange knowing languages, or not."""
    x = r.get("bids", "exchange") or {}
    rows = [[way.replace("_", " "), _pct(e["coverage"]), _n(e["transfers_per_participant"], 2),
             _pct(e["in_language_at_end"])] for way, e in (x.get("ways") or {}).items()]
    return _table([f"the exchange ({_n(x.get('sets'))} sets, others' knowledge)",
                   "coverage in their language", "transfers a participant",
                   "in their language at the end"], rows)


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
