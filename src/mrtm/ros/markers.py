"""What a person looks at in RViz: the building as markers, a guide's planned stops as a
path, its group and topic as text over the robot, the other guides where they are.

Everything is in ``map`` (floor F at ``Building.z_of(F)``) except the text and body over a
robot, which ride on its ``<robot>/base_link``.
"""
from __future__ import annotations

import math
from typing import Iterable

import rospy
from geometry_msgs.msg import Point
from nav_msgs.msg import Path
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from mrtm.collab.status import GuideStatus
from mrtm.robot.building import Building
from mrtm.ros.frames import MAP_FRAME, base_frame, pose_stamped

__all__ = ["building_markers", "planned_path", "guide_markers", "robot_colour"]

_FLOOR = ColorRGBA(0.55, 0.6, 0.65, 0.18)
_CORRIDOR = ColorRGBA(0.75, 0.75, 0.75, 0.9)
_OFFICE = ColorRGBA(0.35, 0.55, 0.85, 0.6)
_ELEVATOR = ColorRGBA(0.95, 0.6, 0.15, 0.95)
_LABEL = ColorRGBA(0.95, 0.95, 0.95, 1.0)
_ROBOTS = [ColorRGBA(0.9, 0.2, 0.2, 1.0), ColorRGBA(0.2, 0.8, 0.3, 1.0),
           ColorRGBA(0.8, 0.3, 0.9, 1.0), ColorRGBA(0.1, 0.8, 0.9, 1.0)]
_STOP = ColorRGBA(1.0, 0.85, 0.0, 0.9)
_BODY = (2.0, 2.0, 1.6)                 # a robot's cylinder, metres
_CAPTION_Z = 2.9                        # a caption's middle over its robot: below the next floor
#: How long a guide's markers stay without a refresh (they are republished every second).
LIFETIME_S = 3.0


def robot_colour(robot: str) -> ColorRGBA:
    """A robot's colour, the same in every node (by the digits of its id, else its name)."""
    digits = "".join(c for c in robot if c.isdigit())
    index = int(digits) - 1 if digits else sum(map(ord, robot))
    return _ROBOTS[index % len(_ROBOTS)]


def _marker(ns: str, mid: int, kind: int, frame: str = MAP_FRAME, colour=_LABEL,
            scale=(1.0, 1.0, 1.0), xyz=(0.0, 0.0, 0.0), stamp=None) -> Marker:
    m = Marker()
    m.header.frame_id = frame
    m.header.stamp = stamp if stamp is not None else rospy.Time(0)
    m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
    m.pose.position.x, m.pose.position.y, m.pose.position.z = xyz
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = scale
    m.color = colour
    return m


def _text(ns, mid, text, xyz, height, frame=MAP_FRAME, colour=_LABEL) -> Marker:
    m = _marker(ns, mid, Marker.TEXT_VIEW_FACING, frame, colour, (0, 0, height), xyz)
    m.text = text
    return m


def building_markers(building: Building) -> MarkerArray:
    """Floors (plates), corridors (lines), offices (blocks, with their numbers), elevator
    areas and the shaft that joins them; namespaces floors, floor_labels, corridors,
    offices, office_labels, elevators."""
    out: list[Marker] = []
    corridors = _marker("corridors", 0, Marker.LINE_LIST, colour=_CORRIDOR,
                        scale=(0.25, 0, 0))
    offices = _marker("offices", 0, Marker.CUBE_LIST, colour=_OFFICE, scale=(2.4, 2.4, 0.8))
    lifts = _marker("elevators", 0, Marker.CUBE_LIST, colour=_ELEVATOR, scale=(2.4, 2.4, 1.2))
    shaft = _marker("elevators", 1, Marker.LINE_STRIP, colour=_ELEVATOR, scale=(0.4, 0, 0))
    for i, floor in enumerate(building.floors()):
        places = building.places(floor=floor)
        z = building.z_of(floor)
        xs, ys = [p.x for p in places], [p.y for p in places]
        plate = _marker("floors", i, Marker.CUBE, colour=_FLOOR,
                        scale=(max(xs) - min(xs) + 6, max(ys) - min(ys) + 6, 0.1),
                        xyz=((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2, z - 0.1))
        out.append(plate)
        out.append(_text("floor_labels", i, f"floor {floor}", (min(xs) - 6, 0, z + 0.5), 1.6))
        for p in places:
            at = Point(p.x, p.y, z + 0.4)
            if p.kind == "office":
                offices.points.append(at)
                out.append(_text("office_labels", len(out), p.id.split("-")[-1],
                                 (p.x, p.y, z + 1.3), 0.7))
            elif p.kind == "elevator":
                lifts.points.append(Point(p.x, p.y, z + 0.6))
                shaft.points.append(Point(p.x, p.y, z))
            for q, _ in sorted(building.neighbours(p.id).items()):
                other = building.place(q)
                if other.floor == floor and p.id < q:
                    corridors.points += [Point(p.x, p.y, z), Point(other.x, other.y, z)]
    return MarkerArray(markers=out + [corridors, offices, lifts, shaft])


def planned_path(building: Building, places: Iterable[str], stamp=None) -> Path:
    """A guide's planned stops, in order, as the route through the building that visits
    them (corridors, elevator rides), a pose per place of the graph, in map. Places not in
    the building (content of another one) are left out."""
    stamp = stamp if stamp is not None else rospy.Time.now()
    stops = [p for p in places if p in building]
    route = stops[:1]
    for a, b in zip(stops, stops[1:]):
        route += building.shortest_path(a, b).places[1:]
    path = Path()
    path.header.frame_id, path.header.stamp = MAP_FRAME, stamp
    for i, place in enumerate(route):
        x, y, z = building.xyz(place)
        nx, ny, _ = building.xyz(route[i + 1]) if i + 1 < len(route) else (x, y, z)
        yaw = math.atan2(ny - y, nx - x) if (nx, ny) != (x, y) else 0.0
        path.poses.append(pose_stamped(x, y, z + 0.3, yaw, MAP_FRAME, stamp))
    return path


def _caption(mid: int, status: GuideStatus, frame: str, xyz) -> Marker:
    """A guide's id, topic and group (the members' ids, pseudonymous on a team that keeps
    visitors' data to itself: captions are recorded in bags), above ``xyz`` of ``frame``."""
    group = f"group of {len(status.group)}: " + ", ".join(m.id for m in status.group) \
        if status.group else "no group"
    x, y, z = xyz
    return _text("captions", mid, f"{status.robot}: {status.topic or 'no topic'}\n{group}",
                 (x, y, z + _CAPTION_Z), 1.0, frame)


def guide_markers(me: GuideStatus, peers: Iterable[GuideStatus], building: Building,
                  stops: Iterable[str] = ()) -> MarkerArray:
    """This guide's body and caption on its base_link, its planned ``stops``; each other
    guide's body and caption at its location (what it last said on the team bus).
    Namespaces robots, captions, stops."""
    frame = base_frame(me.robot)
    out = [_marker("robots", 0, Marker.CYLINDER, frame, robot_colour(me.robot), _BODY,
                   (0, 0, _BODY[2] / 2)), _caption(0, me, frame, (0, 0, 0))]
    spheres = _marker("stops", 0, Marker.SPHERE_LIST, colour=_STOP, scale=(1.2, 1.2, 1.2))
    spheres.points = [Point(x, y, z + 0.6) for x, y, z in
                      (building.xyz(p) for p in stops if p in building)]
    out.append(spheres)
    for i, peer in enumerate(sorted(peers, key=lambda s: s.robot), start=1):
        if peer.robot == me.robot or peer.location not in building:
            continue
        x, y, z = building.xyz(peer.location)
        out.append(_marker("robots", i, Marker.CYLINDER, colour=robot_colour(peer.robot),
                           scale=_BODY, xyz=(x, y, z + _BODY[2] / 2)))
        out.append(_caption(i, peer, MAP_FRAME, (x, y, z)))
    for m in out:
        m.lifetime = rospy.Duration(LIFETIME_S)
    return MarkerArray(markers=out)
