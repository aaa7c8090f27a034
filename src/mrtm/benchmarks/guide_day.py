"""The ``guide_day`` part of results/bench.json: two guides' memory over a simulated day.

Two real tour guides (``mrtm.tour.TourGuideApp`` with their knowledge bases, planner and
exchange protocol) guide group after group through the evaluation's generated building
for 24 hours from 08:00 in simulated time: a group of five joins each guide, hears what the
planner chooses (30 s an item, driving at 0.75 m/s over the building graph), exchanges
participants on shared floors, and leaves after 40 minutes or when nothing is left for
it; then the next group comes. Messages between the guides are delivered at once, in
order, in this process. Every simulated hour the process's Python heap is measured
(``tracemalloc``, after a collection).

``housekeeping``: as the guides run (a visitor forgotten an hour after their tour with a
guide ended, the knowledge base compacted every hour). ``baseline``: the same day with
housekeeping off (nothing forgotten, nothing compacted), in the same run, as every guide
ran before it had any.
"""
from __future__ import annotations

import gc
import logging
import math
import random
import statistics
import threading
import time
import tracemalloc
from collections import deque
from datetime import datetime, timezone

log = logging.getLogger(__name__)

__all__ = ["run"]

HOURS = 24
GROUP = 5
TOUR_S = 40 * 60.0
ITEM_S = 30.0
SPEED_MPS = 0.75
_START = datetime(2026, 1, 5, 8, 0, tzinfo=timezone.utc).timestamp()


class _Day:
    """Two guides, each touring in a thread of its own, on one simulated clock: a guide
    driving or speaking sleeps in simulated time; when every guide sleeps, time moves on
    to the next wake-up, a second at a time, ticking the guides and delivering what they
    sent (beats, statuses, hand-overs) in between."""

    def __init__(self, housekeeping: bool, seed: int, hours: int):
        from mrtm.core.clock import ManualClock
        from mrtm.robot.distances import BuildingDistances
        from mrtm.evaluation.generator import SetConfig, generate_set
        from mrtm.kb import KnowledgeBase
        from mrtm.tour import GuideSettings, TourGuideApp
        self.rng = random.Random(seed)
        self.clock = ManualClock(_START)
        self.end = _START + hours * 3600.0
        test = generate_set(SetConfig(participants_per_robot=0), seed)
        self.topics = test.config.topics
        graph = test.to_graph()
        self.places = places = BuildingDistances(test.building)
        settings = GuideSettings(strategy="others_knowledge", exchange_on="proximity",
                                 retention_s=3600.0 if housekeeping else math.inf)
        self.queue: deque = deque()
        self.cv = threading.Condition()
        self.wakes: dict[str, float] = {}
        self.touring = 0
        self.apps = {}
        for r in test.robots:
            kb = KnowledgeBase(robot=r.id, origin=r.id)
            kb.add_graph(graph)
            app = TourGuideApp(
                r.id, kb, r.topics, places, test.start, drive=self._driver(r.id),
                say=self._say, ask=lambda pid, key, q: "", send=self.queue.append,
                publish=self.queue.append, floor_of=places.floor, settings=settings,
                clock=self.clock.now, incarnation=1)
            if not housekeeping:
                app.visitor_data.compact_every_s = math.inf
                app.visitor_data._next_compact = math.inf
            self.apps[r.id] = app
        self.visitors = 0

    # -- simulated time ----------------------------------------------------------------
    def sleep(self, seconds: float) -> None:
        me = threading.current_thread().name
        with self.cv:
            self.wakes[me] = wake = self.clock.now() + seconds
            self.cv.notify_all()
            while self.clock.now() < wake:
                self.cv.wait()
            del self.wakes[me]
            self.cv.notify_all()

    def _driver(self, robot: str):
        def drive(place: str) -> bool:
            self.sleep(self.places.distance(self.apps[robot].location, place) / SPEED_MPS)
            return True
        return drive

    def _say(self, text: str, language: str) -> None:
        self.sleep(ITEM_S)

    def _deliver(self) -> None:
        from mrtm.collab.status import GuideStatus
        while self.queue:
            msg = self.queue.popleft()
            for robot, app in self.apps.items():
                if isinstance(msg, GuideStatus):
                    app.on_status(msg)
                elif msg.to == robot:
                    app.handle(msg)

    def run(self, on_hour) -> None:
        """Tour until the end of the day; ``on_hour()`` at each simulated hour."""
        threads = [threading.Thread(target=self._tour, args=(app,), name=app.robot,
                                    daemon=True) for app in self.apps.values()]
        self.touring = len(threads)
        for t in threads:
            t.start()
        next_hour = _START + 3600.0
        with self.cv:
            while self.touring:
                now = self.clock.now()
                if len(self.wakes) < self.touring or any(w <= now for w in self.wakes.values()):
                    self.cv.wait(0.5)
                    continue
                self.clock.advance_to(min(min(self.wakes.values()), now + 1.0))
                self._deliver()
                for app in self.apps.values():
                    app.tick()
                self._deliver()
                if self.clock.now() >= next_hour:
                    next_hour += 3600.0
                    on_hour()
                self.cv.notify_all()
        for t in threads:
            t.join()

    # -- a guide's day -----------------------------------------------------------------
    def _tour(self, app) -> None:
        try:
            since = -math.inf
            while self.clock.now() < self.end:
                members = app.members()
                if not members or self.clock.now() - since >= TOUR_S:
                    self._end_tour(app)
                    self._new_group(app)
                    since = self.clock.now()
                if app.next_topic() is None:
                    self._end_tour(app)
                    self.sleep(60.0)              # the next group arrives
        finally:
            with self.cv:
                self.touring -= 1
                self.cv.notify_all()

    def _new_group(self, app) -> None:
        from mrtm.semantic.concepts import Participant
        for _ in range(GROUP):
            with self.cv:
                self.visitors += 1
                n = self.visitors
            interests = frozenset(self.rng.sample(self.topics, 2))
            app.admit(Participant(f"v-{n:08x}", interests, profile={"name": f"Visitor {n}"}))

    def _end_tour(self, app) -> None:
        with app.lock:
            for pid in app.members():
                app.guide.dismiss(pid)


def _heap_mb() -> float:
    gc.collect()
    return tracemalloc.get_traced_memory()[0] / 2 ** 20


def _one_day(housekeeping: bool, hours: int, seed: int) -> dict:
    tracemalloc.start()
    started = time.perf_counter()
    day = _Day(housekeeping, seed, hours)
    samples = [round(_heap_mb(), 2)]
    day.run(lambda: samples.append(round(_heap_mb(), 2)))
    tracemalloc.stop()
    apps = list(day.apps.values())
    late = samples[len(samples) // 2:]
    slope = statistics.linear_regression(range(len(late)), late).slope if len(late) > 1 else 0.0
    return {"heap_mb_each_hour": samples, "heap_mb_after_1h": samples[1],
            "heap_mb_end": samples[-1],
            "growth_mb_per_hour_second_half": round(slope, 3),
            "visitors": day.visitors, "told": sum(a.told_count for a in apps),
            "exchanges": sum(a.exchanges for a in apps),
            "transfers": sum(a.transfers_in() for a in apps),
            "tours_in_kbs": [len(a.kb.tours_log.key) for a in apps],
            "roster_records": [len(a.guide.roster.records()) for a in apps],
            "compactions": sum(a.visitor_data.compactions for a in apps),
            "wall_s": round(time.perf_counter() - started, 1)}


def _in_a_process(housekeeping: bool, hours: int, seed: int) -> dict:
    """One day in a fresh interpreter, so that neither day's heap holds the other's."""
    import json
    import subprocess
    import sys
    argv = [sys.executable, "-m", "mrtm.benchmarks.guide_day", "--hours", str(hours),
            "--seed", str(seed), "--one-day", "on" if housekeeping else "off"]
    out = subprocess.run(argv, capture_output=True, text=True, check=True, timeout=3600)
    return json.loads(out.stdout)


def run(hours: int = HOURS, seed: int = 0) -> dict:
    """Measure and return the ``guide_day`` part (see the module docstring)."""
    return {"hours": hours, "guides": 2, "group": GROUP, "tour_minutes": TOUR_S / 60,
            "housekeeping": _in_a_process(True, hours, seed),
            "baseline": _in_a_process(False, hours, seed),
            "method": "tracemalloc current Python heap of a process holding both guides, "
                      "after gc.collect(), at the start of each simulated hour"}


def main(argv=None) -> int:
    """Print ``run()`` as JSON (``--hours N`` for a shorter day; ``--one-day on|off``: one
    day, with or without housekeeping, in this process)."""
    import argparse
    import json
    p = argparse.ArgumentParser(prog="python -m mrtm.benchmarks.guide_day")
    p.add_argument("--hours", type=int, default=HOURS)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--one-day", choices=("on", "off"))
    args = p.parse_args(argv)
    logging.basicConfig(level=logging.ERROR)
    if args.one_day:
        print(json.dumps(_one_day(args.one_day == "on", args.hours, args.seed)))
    else:
        print(json.dumps(run(args.hours, args.seed), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
