"""results/demo/report.html: the day in plots (coverage, paths, exchanges) and words."""
from __future__ import annotations

import base64
import html
import io
from pathlib import Path

__all__ = ["write_report", "read_bag", "bag_summary", "summary_rows"]


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode()


def _coverage(summary, plt):
    cov = summary["coverage_by_participant"]
    fig, ax = plt.subplots(figsize=(7, 3))
    ids = sorted(cov)
    ax.bar(ids, [100 * cov[i] for i in ids], color="#3a7")
    ax.set_ylabel("coverage (%)")
    ax.set_ylim(0, 100)
    ax.set_title("Content heard on each participant's interests")
    return fig


def read_bag(path: Path, robot: str, building) -> dict:
    """What a CoBot's bag holds for the report: its track ((floor, x, y) of each pose), its
    guide's planned routes (each Path, as (floor, x, y) points) and a count of messages per
    topic."""
    import rosbag
    track, routes, counts = [], [], {}

    def point(p):
        return building.floor_at(p.z), p.x, p.y

    with rosbag.Bag(str(path)) as bag:
        for topic, msg, _ in bag.read_messages():
            counts[topic] = counts.get(topic, 0) + 1
            if topic == f"/{robot}/pose":
                track.append(point(msg.pose.position))
            elif topic == f"/{robot}/tour_guide/path" and msg.poses:
                routes.append([point(q.pose.position) for q in msg.poses])
    return {"track": track, "routes": routes, "topics": counts}


def bag_summary(bags: dict) -> dict:
    """summary.json's lines on the bags: path and messages per topic."""
    return {robot: {"bag": str(path), "topics": data["topics"]}
            for robot, (path, data) in bags.items()}


def _names(items) -> str:
    return ", ".join(str(i) for i in items) or "nobody"


def _counts(counts: dict, unit: str) -> str:
    return "; ".join(f"{k}: {v:,} {unit}" for k, v in counts.items()) or "none"


def summary_rows(s: dict) -> list[tuple[str, str]]:
    """summary.json as a person reads it: (what, how much) rows, every number in words."""
    bus = s.get("team_bus", {})
    kinds = sorted(bus.get("kinds", {}).items(), key=lambda kv: -kv[1])
    rows = [
        ("Visitors", f"{s['visitors']}: {s['toured']} toured, {s['escorted']} escorted to "
                     f"their host, {s['escorts_declined']} declined an escort"),
        ("Robots", _names(s["robots"])),
        ("Coverage", f"{s['coverage']:.0%} of what the touring visitors could hear, "
                     "on average"),
        ("Hand-overs between guides", str(s["transfers"])),
        ("Lost or in two groups", f"{s['participants_lost']} lost "
                                  f"({_names(s.get('lost', []))}), "
                                  f"{s['participants_duplicated']} in two groups "
                                  f"({_names(s.get('duplicated', []))})"),
    ]
    for robot, members in s.get("groups", {}).items():
        rows.append((f"{robot}'s group at the end", _names(members)))
    if s.get("told"):
        rows.append(("Items told", _counts(s["told"], "items")))
    for r in s.get("returning", []):
        rows.append((f"{r['visitor']} came back", f"at minute {r['came_back_at_min']:g} with "
                     f"a return code: {len(r['first_visit'])} items heard on the first visit "
                     f"({r['heard_before']} known to her guide when she came back), "
                     f"{len(r['second_visit'])} on the second, "
                     f"{len(r['told_again_for_the_group'])} of them heard before, told for "
                     f"others of the group new to them; told again when nobody in the "
                     f"group was new to it: {len(r['told_again_for_nobody'])}"))
    for c in s.get("content_changes", []):
        what = ", ".join(filter(None, [c["item"] and f"adds {c['item']}",
                                       c["retired"] and f"retires {', '.join(c['retired'])}"]))
        rows.append((f"Content change at minute {c['at_min']:g}",
                     f"{c.get('published', 'refused: ' + str(c.get('error')))}: {what}; taken by "
                     f"{_names(c.get('taken_by', []))}; the new item told by "
                     f"{_names(c['item_told_by'])}; retired items told after: "
                     f"{c['retired_told_after']}"))
    rows.append(("Day", f"{s['simulated_minutes']:g} simulated minutes, played "
                        f"{s['time_scale']:g} times faster than real time"))
    if bus:
        rows.append(("Team bus", f"{bus['messages']:,} messages, {bus['bytes'] / 1000:,.1f} kB, "
                                 f"{bus['undecoded']} not decodable; recorded in "
                                 f"{Path(bus['log']).name}"))
        rows.append(("Team bus by kind", "; ".join(f"{k} {n:,}" for k, n in kinds) or "none"))
    for robot, bag in s.get("bags", {}).items():
        topics = bag["topics"]
        rows.append((f"{robot}'s rosbag", f"{sum(topics.values()):,} messages on "
                                          f"{len(topics)} topics, in {Path(bag['bag']).name}"))
    return rows


def _runs(points, floor):
    """The stretches of ``points`` on ``floor``, as ([x], [y])."""
    runs, run = [], []
    for f, x, y in points:
        if f == floor:
            run.append((x, y))
        elif run:
            runs.append(run)
            run = []
    return [([x for x, _ in r], [y for _, y in r]) for r in runs + ([run] if run else [])]


def _paths(bags, building, plt):
    floors = sorted({f for _, data in bags.values() for f, _, _ in data["track"]}) or [1]
    cols = min(3, len(floors))
    rows = (len(floors) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.5 * cols, 2.4 * rows), squeeze=False)
    colours = ["#c33", "#36c", "#393", "#c80"]
    for ax, floor in zip(axes.flat, floors):
        places = building.places(floor=floor)
        ax.scatter([p.x for p in places], [p.y for p in places], s=12, c="#bbb")
        for i, (robot, (_, data)) in enumerate(sorted(bags.items())):
            colour = colours[i % 4]
            for k, (xs, ys) in enumerate(r for route in data["routes"]
                                         for r in _runs(route, floor)):
                ax.plot(xs, ys, "-", lw=1.2, alpha=0.5, color=colour,
                        label=f"{robot} planned" if k == 0 else None)
            seen = _runs(data["track"], floor)
            ax.scatter([x for xs, _ in seen for x in xs], [y for _, ys in seen for y in ys],
                       s=4, color=colour, label=f"{robot} was here" if seen else None)
        ax.set_title(f"floor {floor}")
        ax.set_xticks([])
        ax.set_yticks([])
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, loc="upper right")
    for ax in list(axes.flat)[len(floors):]:
        ax.axis("off")
    fig.suptitle("The guides' planned routes and where they were, from their rosbags")
    return fig


def _exchanges(history, plt):
    fig, ax = plt.subplots(figsize=(7, 3))
    by_robot: dict[str, list] = {}
    for t, s in history:
        by_robot.setdefault(s.robot, []).append((t, len(s.group), s.transfers_in))
    for robot, rows in sorted(by_robot.items()):
        ax.step([r[0] for r in rows], [r[1] for r in rows], where="post", label=f"{robot} group")
        ax.step([r[0] for r in rows], [r[2] for r in rows], where="post", linestyle="--",
                label=f"{robot} taken over")
    ax.set_xlabel("simulated minutes after opening")
    ax.set_ylabel("participants")
    ax.set_title("Groups and participants taken over from the other guide")
    ax.legend(fontsize=7)
    return fig


def write_report(out: Path, summary: dict, history, building, transcript, bags: dict) -> Path:
    """``bags``: {robot: (bag path, read_bag's dict)}."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figures = []
    for title, make in (("Coverage", lambda: _coverage(summary, plt)),
                        ("Paths", lambda: _paths(bags, building, plt)),
                        ("Exchanges", lambda: _exchanges(history, plt))):
        fig = make()
        figures.append((title, _png(fig)))
        plt.close(fig)
    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
                   for k, v in summary_rows(summary))
    shot = out / "guide_interface.png"
    shot_html = (f'<h2>Robot Guide Interface at the end of the day</h2><img src="data:image/png;'
                 f'base64,{base64.b64encode(shot.read_bytes()).decode()}" width="900">'
                 if shot.exists() else "")
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>mrtm demo day</title>
<style>body{{font-family:sans-serif;margin:1.5em}}td,th{{text-align:left;padding:.1em .6em;
border-bottom:1px solid #ddd;font-size:.9em}}pre{{background:#f4f4f4;padding:.5em;font-size:.8em}}
</style></head><body><h1>A day of reception and tours</h1><table>{rows}</table>
{''.join(f'<h2>{t}</h2><img src="data:image/png;base64,{b}">' for t, b in figures)}
{shot_html}<h2>At Tank's desk</h2><pre>{html.escape(chr(10).join(transcript))}</pre>
</body></html>"""
    path = out / "report.html"
    path.write_text(page)
    return path


def followups(log_path, roster_file, key_file, returning, changes,
              ended: float = float("inf")) -> dict:
    """The returning visitors (what they heard on each visit, any item twice) and the
    content changes (who told each new item, any retired item told after), from every
    tour record the team bus's log holds (opened with the team key). ``returning``: (the
    day's id, pseudonym, minute, items heard before, epoch s) of each return; ``changes``:
    the content changes published (``World._publish``); ``ended``: the day's end (epoch s),
    after which the robots are stopping (a guide left alone takes the others' visitors)."""
    from mrtm.collab.status import TourRecord
    from mrtm.security.keys import load_key
    from mrtm.security.privacy import Sealer
    from mrtm.wire import collab_codec
    from mrtm.wire.codec import DecodeError
    from mrtm.wire.logs import log_opener, read_team_log
    sealer = Sealer(load_key(key_file))
    records: dict[tuple[str, int], TourRecord] = {}
    for event in read_team_log(log_path, log_opener(roster_file)):
        if event.kind == "guide_record":
            try:
                r = collab_codec.decode_record(event.payload, sealer)
            except DecodeError:
                continue
            if isinstance(r, TourRecord) and r.utime <= ended * 1e6:
                records[(r.robot, r.seq)] = r        # a record sent again counts once
    told = sorted(records.values(), key=lambda r: r.utime)
    back = []
    heard_by: dict[str, set] = {}           # who had heard each item, as the day went
    gained: dict[tuple[str, int], bool] = {}  # a telling: someone of its group new to it
    for r in told:
        before = heard_by.setdefault(r.content, set())
        gained[(r.robot, r.seq)] = bool(set(r.members) - before)
        before |= set(r.members)
    for first, pid, at_min, heard_before, came in returning:
        heard, once, again = [r for r in told if pid in r.members], set(), []
        for r in heard:
            if r.content in once:
                again.append(r)
            once.add(r.content)
        back.append({"visitor": first, "came_back_at_min": at_min,
                     "heard_before": heard_before,
                     "first_visit": [r.content for r in heard if r.utime < came * 1e6],
                     "second_visit": [r.content for r in heard if r.utime >= came * 1e6],
                     # told to the group again, for others in it who had not heard it ...
                     "told_again_for_the_group": sorted({r.content for r in again}),
                     # ... or when nobody in it was new to it: the guide did not plan
                     # around what the group had heard
                     "told_again_for_nobody": sorted({r.content for r in again
                                                      if not gained[(r.robot, r.seq)]})})
    done = []
    for c in changes:
        after = [r for r in told if r.utime >= c["utime"]]
        done.append({k: c[k] for k in ("at_min", "status", "published", "item",
                                          "retired", "taken_by", "missing", "error")
                        if k in c} | {
            "item_told_by": sorted({r.robot for r in after if r.content == c["item"]}),
            "retired_told_after": sum(1 for r in after if r.content in c["retired"])})
    return {"returning": back, "content_changes": done}
