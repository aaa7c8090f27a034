"""What RViz is sent: the building, a guide's planned route, the guides' bodies and
captions (no master needed)."""
from visualization_msgs.msg import Marker

from mrtm.collab.status import GuideStatus, Member
from mrtm.robot.building import load
from mrtm.ros.markers import building_markers, guide_markers, planned_path, robot_colour

BUILDING = load()


def test_the_building_has_a_plate_and_label_per_floor_and_every_office_and_elevator():
    markers = building_markers(BUILDING).markers
    by_ns = {}
    for m in markers:
        by_ns.setdefault(m.ns, []).append(m)
    assert len(by_ns["floors"]) == len(by_ns["floor_labels"]) == 9
    assert by_ns["floor_labels"][6].text == "floor 7" and by_ns["floors"][6].pose.position.z < 24
    offices = len(BUILDING.places("office"))
    assert len(by_ns["office_labels"]) == offices and "7412" in {m.text for m in
                                                                 by_ns["office_labels"]}
    (cubes,) = [m for m in by_ns["offices"] if m.type == Marker.CUBE_LIST]
    assert len(cubes.points) == offices
    assert {m.header.frame_id for m in markers} == {"map"}
    assert len({(m.ns, m.id) for m in markers}) == len(markers)


def test_the_path_follows_the_building_from_stop_to_stop():
    path = planned_path(BUILDING, ["Office-3001", "Nowhere", "Office-3002", "Office-7412"],
                        stamp=0)
    places = [BUILDING.nearest(p.pose.position.x, p.pose.position.y, p.pose.position.z).id
              for p in path.poses]
    assert places[0] == "Office-3001" and places[-1] == "Office-7412"
    assert places[:3] == ["Office-3001", "Hall-3-1", "Office-3002"]
    assert "Elevator-3" in places and "Elevator-7" in places      # rides the elevator
    assert path.header.frame_id == "map" and planned_path(BUILDING, [], stamp=0).poses == []


def test_a_guides_body_and_caption_ride_on_its_base_and_the_others_are_where_they_said():
    me = GuideStatus("cobot1", topic="research", location="Office-3001",
                     group=(Member("anna", "Anna", "", "", "", ()), Member("bob", "", "", "", "", ())))
    other = GuideStatus("cobot2", topic="history", location="Office-7412")
    lost = GuideStatus("cobot3", location="Somewhere-else")
    markers = guide_markers(me, [other, lost, me], BUILDING, ["Office-3002", "Nowhere"]).markers
    mine = [m for m in markers if m.header.frame_id == "cobot1/base_link"]
    assert [m.ns for m in mine] == ["robots", "captions"]
    assert mine[1].text == "cobot1: research\ngroup of 2: anna, bob"   # ids, no names
    (stops,) = [m for m in markers if m.ns == "stops"]
    assert len(stops.points) == 1 and stops.points[0].z > 8.0
    theirs = [m for m in markers if m.header.frame_id == "map" and m.ns != "stops"]
    assert [m.ns for m in theirs] == ["robots", "captions"]
    assert theirs[0].pose.position.x == 44.0 and theirs[0].color == robot_colour("cobot2")
    assert robot_colour("cobot1") != robot_colour("cobot2")
    assert all(m.lifetime.to_sec() > 0 for m in markers)
