"""The day of config/visitors.yaml, validated into plain values."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from mrtm.core.errors import ConfigError
from mrtm.tour.group import member_from_yaml
from mrtm.tour.settings import GuideSettings

__all__ = ["Arrival", "ContentEvent", "Day", "load_day"]


@dataclass(frozen=True)
class Arrival:
    at_min: float
    visitor: dict | None = None          # a visit: id, name, person, escort
    tour: tuple[dict, ...] = ()          # a tour group: its members' profiles
    leaves: str = ""                     # a toured visitor who leaves their tour


@dataclass(frozen=True)
class ContentEvent:
    """An operator's content change at ``at_min``: ``item`` (the interface form's fields:
    id, place, topic, level, texts) and the ids it retires."""
    at_min: float
    item: dict | None = None
    retire: tuple[str, ...] = ()


@dataclass(frozen=True)
class Day:
    time_scale: float
    content_seed: int
    guides: dict
    strategy: str
    exchange_on: str
    arrivals: tuple[Arrival, ...]
    answers: dict = field(default_factory=dict)
    changes: tuple[ContentEvent, ...] = ()

    @property
    def visitors(self) -> int:
        return sum(1 if a.visitor else len(a.tour) for a in self.arrivals if not a.leaves)


def load_day(path) -> Day:
    """ValueError names the file and the entry that is wrong."""
    path = Path(path)
    data = yaml.safe_load(path.read_text()) or {}

    def fail(where, problem):
        raise ConfigError(f"{path}: {where}: {problem}")

    if not isinstance(data.get("day"), list) or not data["day"]:
        fail("day", "a list of arrivals")
    guides = data.get("guides") or {}
    if not isinstance(guides, dict) or not guides:
        fail("guides", "a mapping of robot ids to {topics, start}")
    arrivals = []
    for i, item in enumerate(data["day"]):
        where = f"day[{i}]"
        if not isinstance(item, dict) or not isinstance(item.get("at"), (int, float)):
            fail(where, "needs 'at' (simulated minutes)")
        if sum(k in item for k in ("visitor", "tour", "leaves")) != 1:
            fail(where, "exactly one of 'visitor', 'tour' or 'leaves'")
        if "leaves" in item:
            arrivals.append(Arrival(float(item["at"]), leaves=str(item["leaves"])))
        elif "visitor" in item:
            v = item["visitor"]
            if not isinstance(v, dict) or v.get("wants") != "visit" or "person" not in v:
                fail(f"{where}.visitor", "needs id, name, wants: visit, person, escort")
            arrivals.append(Arrival(float(item["at"]), visitor=v))
        else:
            group = item["tour"]
            if not isinstance(group, list) or not group:
                fail(f"{where}.tour", "a list of members with ids")
            for j, m in enumerate(group):   # each a visitor's profile, and their answers
                member_from_yaml(m, f"{path}: {where}.tour[{j}]", path.parent,
                                 ("join", "consent", "returns", "remember"))
            arrivals.append(Arrival(float(item["at"]), tour=tuple(group)))
    ids = [a.visitor["id"] for a in arrivals if a.visitor] + \
        [m["id"] for a in arrivals for m in a.tour]
    if len(ids) != len(set(ids)):
        fail("day", "visitor ids must be unique")
    earlier = set()
    for a in sorted(arrivals, key=lambda a: a.at_min):
        if a.leaves and a.leaves not in earlier:
            fail(f"day: leaves {a.leaves!r}", "no visitor toured before")
        for m in a.tour:
            if m.get("returns") is not None and m["returns"] not in earlier:
                fail(f"day: {m['id']}", f"returns: {m['returns']!r} is no visitor toured "
                     "before")
        earlier |= {m["id"] for m in a.tour}
    changes = []
    for i, c in enumerate(data.get("content") or []):
        where = f"content[{i}]"
        if not isinstance(c, dict) or not isinstance(c.get("at"), (int, float)) or \
                not (isinstance(c.get("item"), dict) or c.get("retire")):
            fail(where, "needs 'at' (simulated minutes) and an 'item', ids to 'retire', or "
                 "both")
        changes.append(ContentEvent(float(c["at"]), c.get("item"),
                                    tuple(str(r) for r in c.get("retire") or ())))
    return Day(float(data.get("time_scale", 30)), int(data.get("content_seed", 0)), guides,
               data.get("strategy", GuideSettings.strategy), data.get("exchange_on", "both"),
               tuple(sorted(arrivals, key=lambda a: a.at_min)), data.get("answers") or {},
               tuple(sorted(changes, key=lambda c: c.at_min)))
