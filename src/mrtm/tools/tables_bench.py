"""The tables of docs/ that ``results/bench.json`` gives (``mrtm.tools.docs``)."""
from __future__ import annotations

from mrtm.tools.tables import Results, _ms, _n, _table, _x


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
