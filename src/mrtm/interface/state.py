"""The team as the interface shows it, from a team listener's registry and guide status,
and the guides' records (plain Python)."""
from __future__ import annotations

from datetime import datetime, timezone

from mrtm.interface.tours import ToursView

__all__ = ["TeamView", "TOURS_SHOWN", "picture_url"]

#: How many of the latest tours the page lists.
TOURS_SHOWN = 100


def picture_url(key: str) -> str:
    """Where the page gets a visitor's picture (``GET /api/picture``)."""
    return f"/api/picture?key={key}"


class TeamView:
    """What ``team`` (a ``TeamListener`` keeping guide status) and ``tours`` (the guides'
    records) know, as the page shows it; ``snapshot()`` is JSON-ready. A guide silent for
    ``stale_s`` is no longer shown as one."""

    def __init__(self, team, building=None, stale_s: float = 10.0,
                 tours: ToursView | None = None):
        self.team = team
        self.building = building
        self.stale_s = stale_s
        self.tours = tours or ToursView("interface")
        self.commands: list[dict] = []
        self.bookings: dict[str, list[dict]] = {}       # holder -> its bookings table

    def floors(self) -> list[dict]:
        if self.building is None:
            return []
        out = []
        for f in self.building.floors():
            out.append({"floor": f, "places": [
                {"id": p.id, "kind": p.kind, "x": p.x, "y": p.y}
                for p in self.building.places(floor=f)]})
        return out

    def snapshot(self) -> dict:
        announces = self.team.robots()
        status = self.team.statuses(self.stale_s)
        records = self.tours.records()
        heard: dict[str, list[str]] = {}
        for r in reversed(records):                      # what each visitor heard, in order
            for pid in r.members:
                heard.setdefault(pid, []).append(r.content)
        names = {m.id: m.name for s in status.values() for m in s.group if m.name}
        robots = []
        for robot in sorted(set(announces) | set(status)):
            a, s = announces.get(robot), status.get(robot)
            pos = a.position if a else None
            place = (s.location if s else "") or (pos.place if pos else "")
            xy = self._xy(place, pos)
            robots.append({
                "robot": robot, "kind": a.kind if a else "companion",
                "available": a.available if a else None,
                "provides": sorted(a.provides) if a else [],
                "place": place, "floor": (s.floor if s and s.floor else (pos.floor if pos else 0)),
                "x": xy[0], "y": xy[1],
                "guide": None if s is None else {
                    "topic": s.topic, "next": s.next_location, "told": s.told,
                    "topics": list(s.topics), "transfers_in": s.transfers_in, "tour": s.tour,
                    "group": [m.__dict__ | {
                        "interests": list(m.interests), "heard": heard.get(m.id, []),
                        "picture": picture_url(m.picture)
                        if m.picture and self.tours.picture(m.picture) else ""}
                        for m in s.group],
                    "joining": list(s.joining)},
            })
        tours = [{"robot": r.robot, "seq": r.seq, "place": r.place, "topic": r.topic,
                  "content": r.content, "time": _iso(r.utime),
                  "heard_by": [{"id": p, "name": names.get(p, "")} for p in r.members]}
                 for r in records[:TOURS_SHOWN]]
        bookings = [dict(r, holder=h, tasks=list(r["tasks"]))
                    for h, rows in sorted(self.bookings.items()) for r in rows]
        return {"robots": robots, "tours": tours, "commands": self.commands[-20:],
                "bookings": bookings}

    def _xy(self, place: str, pos) -> tuple[float, float]:
        if pos is not None and pos.place == place and (pos.x or pos.y):
            return pos.x, pos.y
        if self.building is not None and place in self.building:
            p = self.building.place(place)
            return p.x, p.y
        return (pos.x, pos.y) if pos is not None else (0.0, 0.0)


def _iso(utime: int) -> str:
    return datetime.fromtimestamp(utime / 1e6, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
