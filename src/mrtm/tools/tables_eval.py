"""The tables of docs/ that ``results/eval/`` gives (``mrtm.tools.docs``)."""
from __future__ import annotations

from mrtm.tools.tables import Results, _n, _pct, _table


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
