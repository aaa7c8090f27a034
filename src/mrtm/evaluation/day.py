"""A day at the desk: groups with languages and interests arrive, guides that speak some of
the languages are booked for them, first-free or by bids (TourGuide.quote, mrtm.core.bids).

Each seed is one day. The building and its content (every item in English, Spanish and
French) and the guides' topics (3 of the 4, as the evaluation draws them) come from the
seed's generated set; the rest from a stream of its own (``day-<seed>``): each guide's
start (a random office) and languages (``LANGUAGE_SETS``, in turn), and ``groups`` groups
arriving at uniform random times over ``day_s``, each of 1 to ``max_group`` visitors with
one language (``LANGUAGE_SHARES``) and two interests each.

Groups are served first come, first served: a group is booked when it arrives, or when a
guide it may have frees. Bookings:

* ``first_free_any``: the free guide with the lowest id, whatever it speaks (the desk
  before languages): a group whose guide does not speak its language is toured in the
  guide's, and hears nothing in its own.
* ``first_free``: the free guide with the lowest id that speaks the group's language (the
  locator's rule 6).
* ``bids``: every free guide that speaks it quotes (coverage as ``TourGuideApp.offer``:
  the share of the building's content on the group's interests that is on the guide's
  topics; arrival over the building's distances), and the best by the ``coverage`` rule
  wins.
* ``bids_planned``: the same, each guide quoting the coverage of the tour its planner
  would give the group in the window (here, the tour it then gives: the most any quote
  of coverage can pick).

The booked guide drives to the desk (START_PLACE), tours the group alone with the planner
(``SimConfig("ordered")``: ContentGain, Fig. 7; no exchange: concurrent tours do not swap
participants in this experiment) for the desk's tour window (an hour: no stop is started
after it), and is free again where its tour ended.

Per booking: coverage in the visitors' languages (pooled: items on a visitor's interests
heard in their language over all such items of the building), mean and worst wait (from a
group's arrival to its guide at the desk), the share of visitors toured in their language,
and the share of bookings with more than one free guide to choose from.
"""
from __future__ import annotations

import random
import time
from dataclasses import dataclass, replace

from mrtm.core.bids import BidRule, Quote, best, offered
from mrtm.core.languages import group_language
from mrtm.evaluation.generator import SetConfig, TestSet, generate_set
from mrtm.evaluation.simulation import SimConfig, simulate, _distances
from mrtm.robot.building import START_PLACE
from mrtm.semantic.concepts import Participant, Robot

__all__ = ["BOOKING_WAYS", "DayConfig", "simulate_day", "run_days", "exchange_languages",
           "format_table"]

BOOKING_WAYS = ("first_free_any", "first_free", "bids", "bids_planned")
#: The guides' languages, in turn (cobot1 the first).
LANGUAGE_SETS = (("en",), ("en", "es"), ("en", "fr"), ("en", "es", "fr"))
#: The groups' languages, with their shares.
LANGUAGE_SHARES = (("en", 0.5), ("es", 0.3), ("fr", 0.2))


@dataclass(frozen=True)
class DayConfig:
    """One day: ``guides`` guides, ``groups`` groups of 1 to ``max_group`` over ``day_s``."""
    guides: int = 4
    groups: int = 16
    max_group: int = 4
    day_s: float = 8 * 3600.0
    floors: int = 9
    offices_per_floor: int = 32
    guide_topics: int = 3               # of the four, as the evaluation's robots

    def to_dict(self) -> dict:
        return {"guides": self.guides, "groups": self.groups, "max_group": self.max_group,
                "guide_topics": self.guide_topics,
                "day_s": self.day_s, "floors": self.floors,
                "offices_per_floor": self.offices_per_floor,
                "language_sets": [list(s) for s in LANGUAGE_SETS],
                "language_shares": dict(LANGUAGE_SHARES)}


@dataclass
class _Guide:
    id: str
    topics: frozenset[str]
    languages: tuple[str, ...]
    location: str
    free_at: float = 0.0


@dataclass(frozen=True)
class _Group:
    id: str
    arrival: float
    language: str
    members: tuple[Participant, ...]

    @property
    def interests(self) -> frozenset[str]:
        return frozenset(t for p in self.members for t in p.interests)


def _day(cfg: DayConfig, seed: int) -> tuple[TestSet, list[_Guide], list[_Group]]:
    test = generate_set(SetConfig(robots=cfg.guides, participants_per_robot=0,
                                  floors=cfg.floors, offices_per_floor=cfg.offices_per_floor,
                                  robot_interests=cfg.guide_topics),
                        seed)
    rng = random.Random(f"day-{seed}")
    offices = [p.id for p in test.building.places("office")]
    guides = [_Guide(r.id, frozenset(r.topics), LANGUAGE_SETS[i % len(LANGUAGE_SETS)],
                     rng.choice(offices)) for i, r in enumerate(test.robots)]
    codes, shares = zip(*LANGUAGE_SHARES)
    groups = []
    for g in range(cfg.groups):
        language = rng.choices(codes, shares)[0]
        members = tuple(Participant(f"g{g}_{k}", frozenset(rng.sample(test.config.topics, 2)),
                                    frozenset(), {"language": language})
                        for k in range(rng.randint(1, cfg.max_group)))
        groups.append(_Group(f"g{g}", rng.uniform(0, cfg.day_s), language, members))
    groups.sort(key=lambda g: (g.arrival, g.id))
    return test, guides, groups


def _offer(test: TestSet, guide: _Guide, interests) -> int:
    """TourGuideApp.offer over the generated content (every item in every language)."""
    return offered(test.contents.values(), guide.topics, interests)


def _tour(test: TestSet, guide: _Guide, group: _Group, sim: SimConfig):
    return simulate(TestSet(test.config, test.seed, test.contents,
                            [Robot(guide.id, topics=guide.topics, location=START_PLACE,
                                   participants=tuple(p.id for p in group.members))],
                            {p.id: p for p in group.members}), sim)


def _covered(test: TestSet, group: _Group, tour) -> int:
    """Per mille of the group's relevant items its tour tells them."""
    rel = {p.id: {c.id for c in test.contents.values() if c.topic in p.interests}
           for p in group.members}
    total = sum(len(r) for r in rel.values())
    return round(1000 * sum(len(tour.heard[p] & r) for p, r in rel.items()) / total) \
        if total else 0


def _choose(booking: str, test: TestSet, free: list[_Guide], group: _Group, at: float,
            sim: SimConfig) -> _Guide:
    if booking not in ("bids", "bids_planned"):
        return min(free, key=lambda g: g.id)
    dist = _distances(test)
    offer = (lambda g: _offer(test, g, group.interests)) if booking == "bids" else \
        (lambda g: _covered(test, group, _tour(test, g, group, sim)))
    quotes = [Quote(g.id, offer(g), at + dist.distance(g.location, START_PLACE) / sim.speed_mps)
              for g in free]
    won = best(quotes, BidRule("coverage"), at)
    return next(g for g in free if g.id == won.guide)


#: How each tour is simulated: the planner alone, for the desk's tour window of an hour.
TOUR = SimConfig(strategy="ordered", knowledge="ledger", max_time_s=3600.0)


def simulate_day(cfg: DayConfig, seed: int, booking: str, sim: SimConfig | None = None) -> dict:
    """One day of ``seed`` booked by ``booking``: its totals (``run_days`` sums them)."""
    if booking not in BOOKING_WAYS:
        raise ValueError(f"booking {booking!r}: one of {', '.join(BOOKING_WAYS)}")
    sim = sim or TOUR
    test, guides, groups = _day(cfg, seed)
    dist = _distances(test)
    heard = relevant = in_language = visitors = choices = 0
    waits = []
    for group in groups:
        allowed = [g for g in guides
                   if booking == "first_free_any" or group.language in g.languages]
        at = max(group.arrival, min(g.free_at for g in allowed))
        free = [g for g in allowed if g.free_at <= at]
        choices += len(free) > 1
        guide = _choose(booking, test, free, group, at, sim)
        meet = at + dist.distance(guide.location, START_PLACE) / sim.speed_mps
        waits.append(meet - group.arrival)
        tour = _tour(test, guide, group, sim)
        guide.free_at = meet + tour.end_time
        guide.location = tour.locations.get(guide.id) or START_PLACE
        spoken = group.language in guide.languages
        for p in group.members:
            rel = frozenset(c.id for c in test.contents.values() if c.topic in p.interests)
            relevant += len(rel)
            heard += len(tour.heard[p.id] & rel) if spoken else 0
            in_language += spoken
            visitors += 1
    return {"heard": heard, "relevant": relevant, "visitors": visitors,
            "in_language": in_language, "waits": waits, "choices": choices}


def run_days(cfg: DayConfig, seeds: int, seed: int = 0) -> dict:
    """Every booking over ``seeds`` days (seeds ``seed``..): per booking the pooled
    coverage and its spread over the days, mean and worst wait (s), share of visitors
    toured in their language; and ``bids`` against ``first_free``."""
    started = time.perf_counter()
    out: dict = {"config": {**cfg.to_dict(), "seeds": seeds, "seed": seed}, "bookings": {}}
    days = {b: [simulate_day(cfg, s, b) for s in range(seed, seed + seeds)] for b in BOOKING_WAYS}
    share = {b: [d["heard"] / d["relevant"] if d["relevant"] else 1.0 for d in ds]
             for b, ds in days.items()}
    for booking, ds in days.items():
        waits = [w for d in ds for w in d["waits"]]
        out["bookings"][booking] = {
            "coverage": sum(d["heard"] for d in ds) / max(1, sum(d["relevant"] for d in ds)),
            "coverage_min": min(share[booking]), "coverage_max": max(share[booking]),
            "mean_wait_s": sum(waits) / len(waits), "worst_wait_s": max(waits),
            "in_language": sum(d["in_language"] for d in ds)
            / max(1, sum(d["visitors"] for d in ds)),
            "groups": len(waits), "visitors": sum(d["visitors"] for d in ds),
            "with_a_choice": sum(d["choices"] for d in ds) / max(1, len(waits))}
    b, f = out["bookings"]["bids"], out["bookings"]["first_free"]
    points = 100 * (b["coverage"] - f["coverage"])
    extra_wait = b["mean_wait_s"] - f["mean_wait_s"]
    out["bids_over_first_free"] = {
        "coverage_points": points, "mean_wait_s": extra_wait,
        "days_ahead": sum(1 for x, y in zip(share["bids"], share["first_free"]) if x > y),
        "days": seeds, "target": {"coverage_points": 5.0, "mean_wait_s": 30.0},
        "ceiling_points": 100 * (out["bookings"]["bids_planned"]["coverage"] - f["coverage"]),
        "met": points >= 5.0 and extra_wait <= 30.0}
    out["measure_s"] = round(time.perf_counter() - started, 1)
    return out


def format_table(data: dict) -> str:
    rows = [f"{'booking':16s} {'coverage':>9s} {'days':>13s} {'mean wait':>10s} "
            f"{'worst wait':>11s} {'in language':>12s} {'a choice':>9s}"]
    for name, b in data["bookings"].items():
        rows.append(f"{name:16s} {100 * b['coverage']:8.1f}% {100 * b['coverage_min']:5.1f}-"
                    f"{100 * b['coverage_max']:5.1f}% {b['mean_wait_s'] / 60:8.1f} min "
                    f"{b['worst_wait_s'] / 60:8.1f} min {100 * b['in_language']:11.1f}% "
                    f"{100 * b['with_a_choice']:8.0f}%")
    d = data["bids_over_first_free"]
    rows.append(f"bids over first_free: {d['coverage_points']:+.1f} points of coverage, mean "
                f"wait {d['mean_wait_s']:+.0f} s, ahead on {d['days_ahead']} of {d['days']} "
                f"days (target +5 points, at most +30 s: {'met' if d['met'] else 'NOT met'}); "
                f"planned quotes: {d['ceiling_points']:+.1f} points")
    for way, e in (data.get("exchange") or {}).get("ways", {}).items():
        rows.append(f"exchange, {way.replace('_', ' ')}: coverage {100 * e['coverage']:.1f}% "
                    f"in their language, {e['transfers_per_participant']:.2f} transfers a "
                    f"participant, {100 * e['in_language_at_end']:.1f}% in their language "
                    "at the end")
    return "\n".join(rows)


#: The exchange experiment's guides: two, each speaking English and one other language.
EXCHANGE_LANGUAGES = (("en", "es"), ("en", "fr"))


def exchange_languages(sets: int, seed: int = 0, set_config: SetConfig = SetConfig()) -> dict:
    """Two guides ``EXCHANGE_LANGUAGES`` touring the evaluation's sets with others'
    knowledge, each group booked in one language its guide speaks (English or its other,
    at even odds), and the exchange knowing languages (the live rule: a participant moves
    only to a guide that speaks their language and whose group is toured in it) or not.
    Per way: coverage in the visitors' languages (an item heard while their group was
    toured in their language), transfers a participant, the share of participants whose
    group is toured in their language at the end."""
    started = time.perf_counter()
    out: dict = {"sets": sets, "seed": seed, "languages": [list(x) for x in EXCHANGE_LANGUAGES],
                 "strategy": "others_knowledge", "ways": {}}
    for aware in (True, False):
        heard = relevant = moved = people = at_end = 0
        for k in range(seed, seed + sets):
            test = generate_set(set_config, k)
            rng = random.Random(f"exchange-languages-{k}")
            for i, r in enumerate(test.robots):
                language = rng.choice(EXCHANGE_LANGUAGES[i % len(EXCHANGE_LANGUAGES)])
                for pid in r.participants:
                    p = test.participants[pid]
                    test.participants[pid] = Participant(p.id, p.interests, p.knowledge,
                                                         {**p.profile, "language": language})
            sim = SimConfig(strategy="others_knowledge", knowledge="ledger",
                            languages=EXCHANGE_LANGUAGES, language_aware=aware)
            result = simulate(test, sim)
            for pid in test.participants:
                rel = result.relevant[pid]
                relevant += len(rel)
                heard += len(result.heard[pid] & rel)
            moved += len(result.transfers)
            people += len(test.participants)
            for i, (robot, group) in enumerate(sorted(result.groups.items())):
                spoken = group_language([test.participants[p].language for p in group],
                                        EXCHANGE_LANGUAGES[i % len(EXCHANGE_LANGUAGES)])
                at_end += sum(1 for p in group if test.participants[p].language == spoken)
        out["ways"]["language_aware" if aware else "language_blind"] = {
            "coverage": heard / max(1, relevant), "transfers_per_participant": moved / people,
            "in_language_at_end": at_end / people}
    out["measure_s"] = round(time.perf_counter() - started, 1)
    return out
