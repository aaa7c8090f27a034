"""The ``scale`` part of results/bench.json: a month of a team of 20 guides, synthetic.

**The month, at one robot.** 20 guides, 400 told items each a day (one every 90 s from
08:00 to 18:00), two groups of 5 visitors each a day (morning and afternoon: 200 visitors
a day), 30 days, in simulated time (nothing waits). The knowledge bases are those of the
reasoning benchmark (Table 1's sizes: ``mrtm.evaluation.table1``). The robot measured, guide01,
runs in a process of its own, so that its memory is its own: it records its tours, takes
in a delta from each of the 19 others every 15 simulated minutes (each with the 10 tours
that guide told meanwhile; they are real knowledge bases in this process) and exports to
each of them what it lacks (its own new tours: the others are taken to exchange among
themselves too). Every hour each compacts what is older than an hour of the visitors who
left (``KnowledgeBase.compact``; the groups still touring are ``present``), keeps
summaries of them for 7 days (retention) and, at 18:00, when everyone has left, compacts
the day (the others, which only hold their own tours, compact at 18:00 only). ``start`` is measured at the end of day 1, ``end`` at the end of the last day,
both at 17:59, the busiest moment (every afternoon group near the end of its tour):
the process's memory growth since before its knowledge base was made (``kb_rss_mb``),
an export to a peer that has everything (median of 5), one with 10 new tours, a
newcomer's import of the full export, and the slowest ``record_tour`` of that day (wall
clock, and the thread's CPU time beside it: on a shared machine the wall clock also
counts the time other processes held the core).

**Tour records shipped per tour told**, for 2, 8 and 20 robots: the evaluation's
simulation (``mrtm.evaluation``, default set, seed 0, others' knowledge, the robots'
knowledge bases exchanging at every encounter).

**Planning** (``planning``): ``plan_delivery`` for the topic with the most stops of a set
with 512 offices a floor, on the guide's Floorplan (median of 5; beside it, in the same
run, the same plan comparing every place at every step, as it was done before) and on
the evaluation's building graph (the first plan fills the per-floor tables); and
others'-knowledge matching of two groups of 5, 20 and 80 (random knowledge).
"""
from __future__ import annotations

import logging
import multiprocessing as mp
import os
import statistics
import tempfile
import time
from datetime import datetime, timedelta
from pathlib import Path

__all__ = ["run", "main"]

log = logging.getLogger(__name__)

GUIDES, DAYS, TOURS_PER_GUIDE_DAY, GROUP = 20, 30, 400, 5
TICK_S, WINDOW_S, RETENTION_DAYS = 900, 3600, 7
SHIPPED_ROBOTS = (2, 8, 20)
_OPEN = 8          # 08:00
_MONTH = datetime(2012, 3, 1)


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20


def _ms(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


def _stamp(t: datetime) -> str:
    return t.strftime("%Y-%m-%dT%H:%M:%S")


def _material(tmp: Path):
    from mrtm.evaluation.generator import generate_set
    from mrtm.evaluation.table1 import TABLE1_SET
    from mrtm.kb.synthetic import synthetic_ontology
    onto = synthetic_ontology(tmp / "synthetic_guided_tour.ttl")
    return onto, generate_set(TABLE1_SET, seed=0).to_graph()


def _kb(onto, build, robot):
    from mrtm.kb.kb import KnowledgeBase
    kb = KnowledgeBase(onto, robot=robot, origin=robot)
    kb.add_graph(build)
    return kb


def _group(day: int, guide: str, k: int) -> tuple[str, ...]:
    half = "am" if k < TOURS_PER_GUIDE_DAY // 2 else "pm"
    return tuple(f"d{day:02d}_{guide}_{half}{i}" for i in range(GROUP))


def _tour(day, guide, k, contents, people):
    from mrtm.semantic.concepts import GuidedTour
    when = _MONTH + timedelta(days=day - 1, hours=_OPEN, seconds=k * 90)
    item = contents[(k * 7 + int(guide[-2:]) * 31) % len(contents)]
    return GuidedTour(f"{guide}_d{day:02d}_{k:03d}", item, guide, people, _stamp(when))


def _arrivals(day, guide, ks, topics):
    """The visitors whose tour starts within ``ks``, with their profiles."""
    from mrtm.semantic.concepts import Participant
    out = []
    for k in ks:
        if k % (TOURS_PER_GUIDE_DAY // 2) == 0:
            for i, pid in enumerate(_group(day, guide, k)):
                out.append(Participant(pid, frozenset(topics[(i + j) % len(topics)]
                                                      for j in range(2)),
                                       profile={"name": f"Visitor {pid}",
                                                "age": str(20 + i * 9)}))
    return out


class _Robot:
    """The measured robot, in its own process: commands arrive over a pipe."""

    def __init__(self, onto: str, build_ttl: str, robot: str):
        from rdflib import Graph
        build = Graph().parse(data=build_ttl, format="turtle")
        self.onto, self.build = onto, build
        self.base_mb = _rss_mb()
        self.kb = _kb(onto, build, robot)
        self.robot = robot
        self.contents = sorted(c.id for c in self.kb.contents())
        self.worst = self.worst_cpu = 0.0
        self.month_worst = self.month_worst_cpu = 0.0

    def tick(self, arrivals, tours, deltas, peers, group):
        for p in arrivals:
            self.kb.add(self.kb.profile_triples(p))
        for tour in tours:
            wall, cpu = time.perf_counter(), time.thread_time()
            self.kb.record_tour(tour)
            w, c = _ms(wall), (time.thread_time() - cpu) * 1000.0
            if w > self.worst:
                self.worst, self.worst_cpu = w, max(self.worst_cpu, c)
            self.worst_cpu = max(self.worst_cpu, c)
            self.month_worst = max(self.month_worst, w)
            self.month_worst_cpu = max(self.month_worst_cpu, c)
        for data in deltas:
            self.kb.import_delta(data)
        # the others exchange among themselves too: a peer lacks only this robot's tours
        others = {o: n for o, n in self.kb.version_vector().items() if o != self.robot}
        for peer in peers:
            self.kb.export_delta(peer, group, peer_has=others)

    def compact(self, before, present, forget_before):
        report = self.kb.compact(before, present, forget_before)
        report["kb_rss_mb"] = round(_rss_mb() - self.base_mb, 1)
        return report

    def day_start(self):
        self.worst = self.worst_cpu = 0.0

    def measure(self, day, group):
        kb = self.kb
        out = {"kb_rss_mb": round(_rss_mb() - self.base_mb, 1),
               "tours_in_kb": len(kb.tours_log), "facts": len(kb.engine.facts),
               "summaries": len(kb.summaries), "record_tour_worst_ms": round(self.worst, 2),
               "record_tour_worst_cpu_ms": round(self.worst_cpu, 2)}
        probe = f"probe{day}"
        kb.export_delta(probe, group)                       # the probe has it all now
        times = []
        for _ in range(5):
            t = time.perf_counter()
            nothing = kb.export_delta(probe, group)
            times.append(_ms(t))
        out["export_nothing_new_ms"] = round(statistics.median(times), 3)
        out["export_nothing_new_bytes"] = len(nothing)
        times = []
        for rep in range(5):
            for i in range(10):
                kb.record_tour(_tour(day, self.robot, 1000 + rep * 10 + i, self.contents,
                                     group))
            t = time.perf_counter()
            ten = kb.export_delta(probe, group)
            times.append(_ms(t))
        out["export_10_new_ms"] = round(statistics.median(times), 3)
        out["export_10_new_records"] = ten.count(b"\nT ")
        full = kb.export_delta(f"newcomer{day}")
        newcomer = _kb(self.onto, self.build, f"newcomer{day}")
        t = time.perf_counter()
        newcomer.import_delta(full)
        out["newcomer_import_ms"] = round(_ms(t), 1)
        out["newcomer_import_bytes"] = len(full)
        out["newcomer_import_tours"] = full.count(b"\nT ")
        out["process_rss_mb"] = round(_rss_mb(), 1)
        return out


def _serve(conn, onto, build_ttl, robot):
    logging.basicConfig(level=logging.WARNING)
    robot_ = _Robot(onto, build_ttl, robot)
    conn.send(("ready", len(robot_.contents)))
    while True:
        cmd, args = conn.recv()
        if cmd == "stop":
            conn.send((round(robot_.month_worst, 2), round(robot_.month_worst_cpu, 2)))
            return
        answer = getattr(robot_, cmd)(*args)
        if cmd != "tick":                  # ticks are not answered: the team goes on
            conn.send(answer)


def _month(guides: int, days: int, tmp: Path) -> dict:
    onto, build = _material(tmp)
    names = [f"guide{g:02d}" for g in range(1, guides + 1)]
    me, others = names[0], names[1:]
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe()
    proc = ctx.Process(target=_serve, args=(child, str(onto),
                                            build.serialize(format="turtle"), me))
    proc.start()

    def ask(cmd, *args):
        parent.send((cmd, args))
        return parent.recv() if cmd != "tick" else None

    try:
        ready = parent.recv()
        assert ready[0] == "ready", ready
        team = {g: _kb(onto, build, g) for g in others}
        any_kb = next(iter(team.values())) if team else _kb(onto, build, "guide00")
        contents = sorted(c.id for c in any_kb.contents())
        topics = sorted(t.name for t in any_kb.topics())
        per_tick = TOURS_PER_GUIDE_DAY * TICK_S // 36000
        figures, compactions, nights = {}, [], []
        started = time.perf_counter()
        for day in range(1, days + 1):
            ask("day_start")
            open_ = _MONTH + timedelta(days=day - 1, hours=_OPEN)
            for tick in range(36000 // TICK_S):
                ks = range(tick * per_tick, (tick + 1) * per_tick)
                k = ks[-1]
                deltas = []
                for g, kb in team.items():
                    group = _group(day, g, k)
                    for p in _arrivals(day, g, ks, topics):
                        kb.add(kb.profile_triples(p))
                    for i in ks:
                        kb.record_tour(_tour(day, g, i, contents, _group(day, g, i)))
                    deltas.append(kb.export_delta(me, group))
                mine = [_tour(day, me, i, contents, _group(day, me, i)) for i in ks]
                ask("tick", _arrivals(day, me, ks, topics), mine, deltas, others,
                    _group(day, me, k))
                now = open_ + timedelta(seconds=(tick + 1) * TICK_S)
                if (tick + 1) % (WINDOW_S // TICK_S) == 0 and tick + 1 < 36000 // TICK_S:
                    present = [p for g in names for p in _group(day, g, k + 1)]
                    before = _stamp(now - timedelta(seconds=WINDOW_S))
                    forget = _stamp(now - timedelta(days=RETENTION_DAYS))
                    compactions.append(ask("compact", before, present, forget)["ms"])
            if day in (1, days):
                measured = ask("measure", day, _group(day, me, TOURS_PER_GUIDE_DAY - 1))
                figures.update({k: measured for k, d in (("start", 1), ("end", days))
                                if d == day})
            close = _stamp(open_ + timedelta(hours=10, minutes=1))
            forget = _stamp(open_ - timedelta(days=RETENTION_DAYS))
            night = ask("compact", close, [], forget)
            compactions.append(night["ms"])
            nights.append(night["kb_rss_mb"])
            for kb in team.values():
                kb.compact(close, [], forget)
            log.info("scale: day %d done in %.0f s", day, time.perf_counter() - started)
        month_worst, month_worst_cpu = ask("stop")
    finally:
        proc.join(timeout=30)
        if proc.is_alive():
            proc.kill()
    figures["record_tour_worst_ms_month"] = month_worst
    figures["record_tour_worst_cpu_ms_month"] = month_worst_cpu
    figures["compact_ms_max"] = max(compactions) if compactions else None
    figures["month_s"] = round(time.perf_counter() - started, 1)
    figures["kb_rss_mb_each_night"] = nights
    return figures


def shipped_per_tour_told(robots=SHIPPED_ROBOTS) -> dict:
    """Tour records in the deltas per item told, in the evaluation's simulation."""
    from mrtm.evaluation.generator import SetConfig, generate_set
    from mrtm.evaluation.simulation import SimConfig, simulate
    out = {}
    for r in robots:
        result = simulate(generate_set(SetConfig(robots=r), 0),
                          SimConfig(strategy="others_knowledge"))
        out[str(r)] = round(result.tours_shipped / len(result.provided), 3)
    return out


class _CompareAll:
    """The same distances, without what lets plan_delivery skip places (the baseline)."""

    def __init__(self, plan):
        self.plan, self.distance = plan, plan.distance

    def __contains__(self, place):
        return place in self.plan


def planning(offices: int = 512, groups=(5, 20, 80), repeat: int = 5) -> dict:
    """plan_delivery for the topic with most stops of a set of ``offices`` a floor (the
    Floorplan, then the building graph: a first plan and a later one), and matching."""
    import random
    from mrtm.collab.matching import GuideView, choose_transfers
    from mrtm.robot.distances import BuildingDistances
    from mrtm.evaluation.generator import SetConfig, generate_set
    from mrtm.planner import Floorplan, plan_delivery
    from mrtm.robot.building import START_PLACE
    from mrtm.semantic.concepts import Location, Participant, Robot
    test = generate_set(SetConfig(offices_per_floor=offices), 0)
    topics = test.config.topics
    contents = sorted(test.contents.values(), key=lambda c: c.id)
    topic = max(topics, key=lambda t: len({c.location for c in contents if c.topic == t}))
    group = [Participant(f"p{j}", frozenset(topics)) for j in range(5)]
    robot = Robot("cobot1", topics=frozenset(topics), location=START_PLACE)
    floorplan = Floorplan([Location(p.id, p.floor, p.x, p.y, p.kind)
                           for p in test.building.places()])

    def timed(plan, n=repeat):
        times = []
        for _ in range(n):
            t = time.perf_counter()
            stops = plan_delivery(robot, topic, group, contents, plan)
            times.append(_ms(t))
        return round(statistics.median(times), 1), len(stops)
    out = {"offices_per_floor": offices}
    out["plan_delivery_ms"], out["plan_delivery_stops"] = timed(floorplan)
    out["plan_delivery_compare_all_ms"] = timed(_CompareAll(floorplan), 1)[0]
    building = BuildingDistances(test.building)
    out["first_plan_building_graph_ms"] = timed(building, 1)[0]
    out["plan_building_graph_ms"] = timed(building)[0]
    rng = random.Random(1)
    ids = sorted(test.contents)

    def people(n, tag):
        return tuple(Participant(f"{tag}{j}", frozenset(rng.sample(topics, 2)),
                                 frozenset(rng.sample(ids, rng.randint(0, len(ids) // 2))))
                     for j in range(n))
    small = generate_set(SetConfig(), 0).contents
    ids = sorted(small)
    out["matching_others_knowledge_ms"] = {}
    for n in groups:
        owner = GuideView("cobot1", frozenset(topics[:3]), people(n, "a"))
        peer = GuideView("cobot2", frozenset(topics[1:]), people(n, "b"))
        t = time.perf_counter()
        choose_transfers("others_knowledge", owner, peer, small, keep_one=False)
        out["matching_others_knowledge_ms"][str(n)] = round(_ms(t), 1)
    return out


def run(guides: int = GUIDES, days: int = DAYS, robots=SHIPPED_ROBOTS) -> dict:
    """Measure and return the ``scale`` section."""
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mrtm-scale-") as tmp:
        month = _month(guides, days, Path(tmp))
    section = {"guides": guides, "days": days, "tours_per_guide_day": TOURS_PER_GUIDE_DAY,
               "visitors_per_day": guides * 2 * GROUP, "start": month["start"],
               "end": month["end"], "shipped_per_tour_told": shipped_per_tour_told(robots),
               "record_tour_worst_ms_month": month["record_tour_worst_ms_month"],
               "record_tour_worst_cpu_ms_month": month["record_tour_worst_cpu_ms_month"],
               "compact_ms_max": month["compact_ms_max"], "month_s": month["month_s"],
               "kb_rss_mb_each_night": month["kb_rss_mb_each_night"],
               "window_s": WINDOW_S, "retention_days": RETENTION_DAYS,
               "exchange_every_s": TICK_S, "planning": planning(),
               "wall_s": round(time.perf_counter() - started, 1)}
    return section


def main(argv=None) -> int:
    """Print ``run()`` as JSON (``--days N --guides N`` for a shorter month)."""
    import argparse
    import json
    p = argparse.ArgumentParser(prog="python -m mrtm.benchmarks.scale")
    p.add_argument("--days", type=int, default=DAYS)
    p.add_argument("--guides", type=int, default=GUIDES)
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    log.setLevel(logging.INFO)
    print(json.dumps(run(args.guides, args.days), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
